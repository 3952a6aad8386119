#include "tools/inspect/report.h"

#include <zlib.h>

#include <cstdlib>
#include <string_view>

#include "codec/famc.h"
#include "codec/io/base64.h"
#include "codec/io/file_io.h"
#include "codec/metrics/metrics.h"
#include "tools/inspect/page_assets.h"
#include "tools/inspect/report_parts.h"

namespace famc::inspect {

namespace {

constexpr const char* kThreeDir = "/usr/share/javascript/three";

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

// A script inlined in a <script> element must not hold "</script", which would end it.
std::string inline_script(std::string code) {
  replace_all(code, "</script", "<\\/script");
  return "<script>\n" + code + "\n</script>\n";
}

// The page holds no URL. The libraries' few are fetched by nothing: the XHTML namespace that
// three.js creates its canvas and image elements in becomes the document's own (the same name),
// and the rest, credits and sources in comments, lose their "//".
std::string without_urls(std::string code) {
  replace_all(code, "\"http://www.w3.org/1999/xhtml\"", "document.documentElement.namespaceURI");
  replace_all(code, "'http://www.w3.org/1999/xhtml'", "document.documentElement.namespaceURI");
  replace_all(code, "://", ": //");
  return code;
}

std::string html_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string_view asset(std::string_view name) {
  for (size_t i = 0; i < kPageAssetCount; ++i)
    if (name == kPageAssets[i].name) return kPageAssets[i].text;
  return {};
}

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

}  // namespace

int detail::Blobs::add(const std::vector<uint8_t>& bytes) {
  Blob b;
  if (bytes.size() >= 4096) {
    uLongf size = compressBound(static_cast<uLong>(bytes.size()));
    std::vector<uint8_t> z(size);
    if (compress2(z.data(), &size, bytes.data(), static_cast<uLong>(bytes.size()), 6) == Z_OK &&
        size < bytes.size()) {
      b.base64 = base64(z.data(), size);
      b.deflated = true;
    }
  }
  if (!b.deflated) b.base64 = base64(bytes);
  encoded_.push_back(std::move(b));
  return static_cast<int>(encoded_.size() - 1);
}

StatusOr<PageLibraries> find_page_libraries() {
  const char* env = std::getenv("FAMC_THREE_DIR");
  const std::string dir = env && *env ? env : kThreeDir;
  PageLibraries libs;
  const std::pair<const char*, std::string*> files[] = {
      {"three.min.js", &libs.three},
      {"examples/js/controls/OrbitControls.js", &libs.orbit_controls}};
  for (const auto& [file, text] : files) {
    const std::string path = dir + "/" + file;
    auto bytes = read_file(path);
    if (!bytes.ok())
      return Status(StatusCode::kIoError,
                    path +
                        ": not found. famc inspect inlines three.js from Debian's libjs-three "
                        "(apt-get install libjs-three), or from $FAMC_THREE_DIR, a folder holding "
                        "three.min.js and examples/js/controls/OrbitControls.js");
    text->assign(bytes->begin(), bytes->end());
  }
  return libs;
}

StatusOr<std::string> build_report(const ReportInput& in, const PageLibraries& libraries,
                                   ReportStats* stats_out) {
  if (!in.stream) return Status(StatusCode::kInvalidArgument, "build_report: no stream");
  ReportStats stats;
  detail::Blobs blobs;
  detail::StreamFacts facts;
  std::string symbols;
  JsonWriter j;
  j.begin_object().field("generator", std::string("famc ") + version());
  detail::write_stream_sections(j, in, facts, symbols, stats);
  size_t frames = 0;
  for (const AnimationSegment& s : facts.segments) frames += s.numberOfFrames - 1;
  j.key("stream").begin_object().field("name", in.name);
  j.field("bytes", uint64_t{in.stream->size()}).field("blob", blobs.add(*in.stream));
  j.field("complete", facts.parse_status.ok()).field("frames", uint64_t{frames});
  j.field("info", in.info).field("symbols", !symbols.empty());
  if (in.mesh) {
    j.field("mesh", in.mesh_name).field("vertices", uint64_t{in.mesh->num_vertices()});
    if (frames > 0)
      j.field("bpvf",
              metrics::bits_per_vertex_frame(in.stream->size(), in.mesh->num_vertices(), frames));
  }
  j.end_object();
  FAMC_TRY(detail::write_view_section(j, in, facts, blobs, stats));
  j.key("notes").values(stats.notes);
  j.end_object();
  std::string data = j.take();
  replace_all(data, "</", "<\\/");  // the same string in JSON; cannot end the script element

  std::string page(asset("inspect.html"));
  if (page.empty())
    return Status(StatusCode::kUnsupported, "internal: the page template is missing");
  std::string style, scripts;
  for (size_t i = 0; i < kPageAssetCount; ++i) {
    const PageAsset& a = kPageAssets[i];
    if (ends_with(a.name, ".css")) style += std::string(a.text);
    if (ends_with(a.name, ".js")) scripts += inline_script(std::string(a.text));
  }
  std::string elements =
      "<script type=\"application/json\" id=\"famc-data\">" + data + "</script>\n";
  if (!symbols.empty()) {
    replace_all(symbols, "</", "<\\/");
    elements += "<script type=\"application/json\" id=\"famc-symbols\">" + symbols + "</script>\n";
  }
  for (size_t i = 0; i < blobs.encoded().size(); ++i) {
    const detail::Blobs::Blob& b = blobs.encoded()[i];
    elements += "<script type=\"application/octet-stream\" id=\"famc-blob-" + std::to_string(i) +
                (b.deflated ? "\" data-deflated=\"1\">" : "\">") + b.base64 + "</script>\n";
  }
  const std::string libs = inline_script(without_urls(libraries.three)) +
                           inline_script(without_urls(libraries.orbit_controls));
  replace_all(page, "<!--famc:title-->", html_escape(in.name));
  replace_all(page, "/*famc:style*/", style);
  // The data last: the placeholders above cannot occur in it.
  const size_t at = page.find("<!--famc:body-end-->");
  if (at == std::string::npos)
    return Status(StatusCode::kUnsupported, "internal: the page template has no body end");
  page.replace(at, 20, elements + libs + scripts);
  if (stats_out) *stats_out = std::move(stats);
  return page;
}

}  // namespace famc::inspect
