#include "codec/decoder/motion_compensation.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "codec/coverage/coverage.h"
#include "codec/decoder/normal_prediction.h"
#include "codec/decoder/parallel.h"
#include "codec/validate/rules.h"

namespace famc::decoder {

namespace {

template <class Signal, class T>
void add_residuals(const Signal& signal, T /*sample type*/, int frames, const MotionContext& m,
                   int threads, std::vector<float>& out) {
  const size_t V = m.centred0->size(), frame_size = V * 3;
  // Per block of residual vectors: their samples in a small buffer, then every frame.
  parallel_for(V, threads, kSignalBlock, [&](size_t begin, size_t end) {
    std::vector<T> buf(kSignalBlock * 3 * static_cast<size_t>(frames));
    std::conditional_t<std::is_same_v<T, float>, std::vector<float>, std::vector<int64_t>> scratch;
    for (size_t p0 = begin; p0 < end; p0 += kSignalBlock) {
      const size_t n = std::min(kSignalBlock, end - p0), stride = n * 3;
      signal.block(p0, n, buf.data(), stride, scratch);
      for (size_t k = 0; k < static_cast<size_t>(frames); ++k) {  // each frame's writes close
        const Vec3f& g = (*m.motion)[k];
        float* frame = &out[k * frame_size];
        const T* r = &buf[k * stride];
        for (size_t i = 0; i < n; ++i) {
          float* x = &frame[static_cast<size_t>((*m.traversal)[p0 + i]) * 3];
          for (int c = 0; c < 3; ++c) x[c] = static_cast<float>(r[i * 3 + c] + x[c]) + g[c];
        }
      }
    }
  });
}

}  // namespace

void predict_frames(const MotionContext& m, size_t begin, size_t end, float* out) {
  const size_t V = m.centred0->size(), frame_size = V * 3;
  for (size_t k = begin; k < end; ++k) {
    float* frame = out + k * frame_size;
    for (size_t v = 0; v < V; ++v) {
      const Vec3f p = m.model->predict((*m.centred0)[v], v, static_cast<int>(k) + 1);
      for (int c = 0; c < 3; ++c) frame[v * 3 + c] = p[c];
    }
  }
}

void predict_coords(const MotionContext& m, int frames, std::vector<float>& out, int threads) {
  out.resize(m.centred0->size() * 3 * static_cast<size_t>(frames));
  parallel_for(static_cast<size_t>(frames), threads, 1,
               [&](size_t begin, size_t end) { predict_frames(m, begin, end, out.data()); });
}

void add_coord_residuals(const UnitCoefficients& q, const syntax::ScalableResiduals& h, bool dct,
                         const DctBasis& basis, const MotionContext& m, int threads,
                         std::vector<float>& out) {
  const int frames = basis.size();
  if (dct)
    add_residuals(DctSignal(q, h, basis), 0.0f, frames, m, threads, out);
  else
    add_residuals(LiftingSignal(q, h), 0.0, frames, m, threads, out);
}

void compensate_coords(const UnitCoefficients& q, const syntax::ScalableResiduals& h, bool dct,
                       const DctBasis& basis, const MotionContext& m, int threads,
                       std::vector<float>& out) {
  predict_coords(m, basis.size(), out, threads);
  add_coord_residuals(q, h, dct, basis, m, threads, out);
}

void compensate_normals(const std::vector<Vec3f>& normals0, const std::vector<int32_t>& predictors,
                        const SkinningModel* model, int frames,
                        const std::function<float(size_t, float)>& add, std::vector<float>& out) {
  const size_t N = normals0.size(), frame_size = N * 3;
  std::vector<Vec3f> n0(normals0);
  for (Vec3f& n : n0) normalise(n);
  out.resize(frame_size * static_cast<size_t>(frames));
  for (int f = 1; f <= frames; ++f) {
    const size_t k = static_cast<size_t>(f - 1);
    for (size_t n = 0; n < N; ++n) {
      Vec3f p = predict_normal(predictors[n], n0[n], model, n, f);
      normalise(p);
      const size_t at = k * frame_size + n * 3;
      Vec3f x;
      for (int c = 0; c < 3; ++c) x[c] = add(at + c, p[c]);
      normalise(x);
      for (int c = 0; c < 3; ++c) out[at + c] = x[c];
    }
  }
}

StatusOr<std::vector<float>> ld_attribute_samples(std::vector<float> signal, size_t count,
                                                  int frames, int transform_type,
                                                  const DctBasis& basis,
                                                  const syntax::LiftLDQuant& lift, int threads) {
  const size_t width = count * 3, F = static_cast<size_t>(frames);
  std::vector<float> out = std::move(signal);
  if (transform_type == 4) {  // the LD carried the temporal DCT spectrum: invert it
    std::vector<float> samples(out.size());
    inverse_dct(basis, out.data(), width, samples.data(), {}, threads);
    return samples;
  }
  if (transform_type == 3) {  // integer lifting, then dequantisation in double
    UnitCoefficients u = empty_unit(static_cast<int>(count), frames);
    u.q.assign(width * F, 0);
    for (size_t k = 0; k < F; ++k)
      for (size_t i = 0; i < width; ++i) {
        const float x = out[k * width + i];
        if (!(std::fabs(x) < 2147483648.0f))
          return rule_error(rule::kLdLosslessRange, "lossless LD value out of range");
        u.q[(i / 3 * F + k) * 3 + i % 3] = static_cast<int32_t>(x);
      }
    for (int c = 0; c < 3; ++c)
      if (lift.max[c] == lift.min[c]) FAMC_COVER(kLiftLdConstant);
    syntax::ScalableResiduals h;
    h.nbits = lift.nBits;
    h.max = lift.max;
    h.min = lift.min;
    const std::vector<double> samples = lifting_samples(u, h, threads);
    for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(samples[i]);
  }
  return out;
}

StatusOr<std::vector<float>> ld_attribute_samples(const LDSignal& rec, int transform_type,
                                                  const DctBasis& basis,
                                                  const syntax::LiftLDQuant& lift, int threads) {
  std::vector<float> signal(rec.values.size() * 3);
  ld_values_as_floats(rec.values.data(), rec.values.size(), signal.data());
  return ld_attribute_samples(std::move(signal), rec.vertices, rec.frames, transform_type, basis,
                              lift, threads);
}

void add_ld_coords(const Vec3d* x, const MotionContext& m, size_t k, float* frame) {
  const size_t V = m.centred0->size();
  const Vec3f& g = (*m.motion)[k];
  for (size_t v = 0; v < V; ++v)
    for (int c = 0; c < 3; ++c)
      frame[v * 3 + c] =
          (static_cast<float>(x[v][static_cast<size_t>(c)]) + frame[v * 3 + c]) + g[c];
}

void compensate_ld_coords(std::vector<float> samples, const MotionContext& m, int frames,
                          std::vector<float>& out, int threads) {
  const size_t V = m.centred0->size(), frame_size = V * 3;
  out = std::move(samples);
  out.resize(frame_size * static_cast<size_t>(frames));
  // Each frame on its own (the same values on any thread).
  parallel_for(static_cast<size_t>(frames), threads, 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const int f = static_cast<int>(k) + 1;
      float* frame = &out[k * frame_size];
      const Vec3f& g = (*m.motion)[k];
      for (size_t v = 0; v < V; ++v) {
        // Float, as the reference: LD value + skinning prediction, then + global motion.
        const Vec3f p = m.model->predict((*m.centred0)[v], v, f);
        for (int c = 0; c < 3; ++c) {
          const float x = frame[v * 3 + c] + p[c];
          frame[v * 3 + c] = x + g[c];
        }
      }
    }
  });
}

}  // namespace famc::decoder
