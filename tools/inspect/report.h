// famc inspect: a stream analyser in one self-contained HTML page (issue 16). The page holds
// the stream's summary (bytes per part, bits per vertex per frame), its canonical trace as a
// tree beside a hex view, the LD frames, famc validate's findings, and the decoded animation in
// a three.js viewer with, given the original, its per-vertex error. Everything is inlined: the
// page fetches nothing. The page's own JavaScript and CSS are tools/inspect/page/*, embedded at
// build time; three.js comes from Debian's libjs-three at run time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "codec/decoder/limits.h"
#include "codec/mesh/animation.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::inspect {

struct ReportInput {
  std::string name;  // the stream, as the page names it
  const std::vector<uint8_t>* stream = nullptr;
  const StaticMesh* mesh = nullptr;  // null: no LD buffer contents, symbols or 3D view
  std::string mesh_name;
  const Animation* original = nullptr;  // null: no error view
  std::string original_name;
  bool symbols = false;    // the CABAC blocks' symbols (needs the mesh)
  size_t view_frames = 0;  // at most this many frames in the 3D view (0: all)
  decoder::DecodeLimits limits;
  std::string info;  // `famc info`'s text, shown in the summary
  int threads = 0;   // decoder threads (0: one per core)
};

// The scripts the page inlines: three.js and its OrbitControls (libjs-three r111).
struct PageLibraries {
  std::string three, orbit_controls;
};

// From $FAMC_THREE_DIR, else /usr/share/javascript/three (three.min.js and
// examples/js/controls/OrbitControls.js); kIoError naming the package when they are missing.
StatusOr<PageLibraries> find_page_libraries();

// What went into the page, for the command's message.
struct ReportStats {
  size_t variants = 0;             // decodes the 3D view offers (layer choices)
  size_t frames_shown = 0;         // frames of the default decode in the 3D view
  std::vector<std::string> notes;  // what the page could not show, and why
};

// The whole page. A stream that fails to parse or decode still gives a page, up to the
// failure; errors are only those of the inputs (an original that does not match the stream)
// and internal ones.
StatusOr<std::string> build_report(const ReportInput& in, const PageLibraries& libraries,
                                   ReportStats* stats = nullptr);

}  // namespace famc::inspect
