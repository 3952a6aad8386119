#include "codec/mesh/formats/draco.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <draco/point_cloud/point_cloud.h>
#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <memory>

namespace famc::formats {

StatusOr<StaticMesh> parse_draco(const uint8_t* data, size_t size, const std::string& name) {
  auto fail = [&](const std::string& msg) {
    return Status(StatusCode::kInvalidStream, fmt::format("{}: Draco: {}", name, msg));
  };
  // libdraco may throw (std::bad_alloc on hostile counts); nothing may escape this library.
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok()) return fail(type.status().error_msg_string());
    draco::Decoder decoder;
    std::unique_ptr<draco::PointCloud> pc;
    const draco::Mesh* mesh = nullptr;
    if (type.value() == draco::TRIANGULAR_MESH) {
      auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
      if (!decoded.ok()) return fail(decoded.status().error_msg_string());
      mesh = decoded.value().get();
      pc = std::move(decoded).value();
    } else if (type.value() == draco::POINT_CLOUD) {
      auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
      if (!decoded.ok()) return fail(decoded.status().error_msg_string());
      pc = std::move(decoded).value();
    } else {
      return fail("unknown geometry type");
    }
    if (pc->num_points() > uint32_t(kMaxVertices)) return fail("too many points");
    // Three numeric components at least (bool attributes would be read from arbitrary bytes).
    auto usable = [](const draco::PointAttribute* a) {
      return a && a->num_components() >= 3 && a->data_type() >= draco::DT_INT8 &&
             a->data_type() <= draco::DT_FLOAT64;
    };
    const draco::PointAttribute* pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!usable(pos)) return fail("no numeric 3D POSITION attribute");
    const draco::PointAttribute* nrm = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    const draco::PointAttribute* col = pc->GetNamedAttribute(draco::GeometryAttribute::COLOR);
    if (!usable(nrm)) nrm = nullptr;
    if (!usable(col)) col = nullptr;

    // One StaticMesh vertex a Draco point (a point is one combination of attribute values).
    StaticMesh m;
    const uint32_t n = pc->num_points();
    auto get = [&](const draco::PointAttribute* a, std::vector<Vec3f>& out, const char* what,
                   float divisor) -> Status {
      out.resize(n);
      for (uint32_t i = 0; i < n; ++i) {
        if (!a->ConvertValue<float>(a->mapped_index(draco::PointIndex(i)), 3, out[i].data()))
          return fail(fmt::format("cannot read the {} of point {}", what, i));
        for (float& f : out[i]) {
          f /= divisor;
          if (!std::isfinite(f))
            return fail(fmt::format("the {} of point {} is not finite", what, i));
        }
      }
      return Status();
    };
    FAMC_TRY(get(pos, m.coords, "position", 1.0f));
    if (nrm) FAMC_TRY(get(nrm, m.normals, "normal", 1.0f));
    if (col) {
      // Unnormalised integer colours: 0..255 for uint8 (normalised ones convert to 0..1).
      const bool raw_u8 = col->data_type() == draco::DT_UINT8 && !col->normalized();
      FAMC_TRY(get(col, m.colors, "colour", raw_u8 ? 255.0f : 1.0f));
    }
    if (mesh) {
      m.faces.resize(mesh->num_faces());
      for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = face[k].value();
          if (v >= n) return fail(fmt::format("face {} has the bad point index {}", f, v));
          m.faces[f][k] = int32_t(v);
        }
      }
    }
    return m;
  } catch (const std::exception& ex) {
    return fail(ex.what());
  }
}

StatusOr<std::vector<uint8_t>> encode_draco(const StaticMesh& m) {
  try {
    draco::Mesh mesh;
    const uint32_t n = uint32_t(m.coords.size());
    mesh.set_num_points(n);
    auto add = [&](draco::GeometryAttribute::Type type, const std::vector<Vec3f>& values) {
      draco::GeometryAttribute ga;
      ga.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(Vec3f), 0);
      const int id = mesh.AddAttribute(ga, true, n);
      draco::PointAttribute* a = mesh.attribute(id);
      for (uint32_t i = 0; i < n; ++i)
        a->SetAttributeValue(draco::AttributeValueIndex(i), values[i].data());
    };
    add(draco::GeometryAttribute::POSITION, m.coords);
    if (!m.normals.empty()) add(draco::GeometryAttribute::NORMAL, m.normals);
    if (!m.colors.empty()) add(draco::GeometryAttribute::COLOR, m.colors);
    mesh.SetNumFaces(m.faces.size());
    for (size_t f = 0; f < m.faces.size(); ++f)
      mesh.SetFace(draco::FaceIndex(uint32_t(f)), {draco::PointIndex(uint32_t(m.faces[f][0])),
                                                   draco::PointIndex(uint32_t(m.faces[f][1])),
                                                   draco::PointIndex(uint32_t(m.faces[f][2]))});
    // No quantisation: floats are stored as they are. Sequential coding keeps the vertex and
    // face order (edgebreaker would reorder both and drop degenerate faces).
    draco::Encoder encoder;
    draco::EncoderBuffer buffer;
    draco::Status st;
    if (m.faces.empty()) {
      encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
      st = encoder.EncodePointCloudToBuffer(mesh, &buffer);
    } else {
      encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
      st = encoder.EncodeMeshToBuffer(mesh, &buffer);
    }
    if (!st.ok())
      return Status(StatusCode::kInvalidArgument,
                    "Draco cannot encode the mesh: " + st.error_msg_string());
    const auto* p = reinterpret_cast<const uint8_t*>(buffer.data());
    return std::vector<uint8_t>(p, p + buffer.size());
  } catch (const std::exception& ex) {
    return Status(StatusCode::kInvalidArgument, std::string("Draco: ") + ex.what());
  }
}

}  // namespace famc::formats
