// famc: the command line. Thin: parse options, call the library, print, set the exit code.
//   0 success, 1 the input is invalid or a file could not be read or written, 2 bad usage.

#include <malloc.h>
#include <signal.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/trace/trace_tsv.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace {

const Command kCommands[] = {
    {"info", "STREAM",
     "Summarise a stream: segments, frames, transform, attributes, bytes per part.", "", cmd_info},
    {"trace", "STREAM [--static-mesh M] [--level L] [-o FILE]",
     "Print the canonical syntax trace (offset, element, value, comment), as the reference "
     "decoder's trace.tsv.",
     "  --static-mesh M  the static mesh (.wrl .off .obj .ply .drc); default NAME.static.wrl "
     "beside\n"
     "                   NAME.famc. Needed for the elements inside LD frame buffers.\n"
     "  --level L        syntax (default: exactly the reference trace's elements), symbols (also\n"
     "                   what each CABAC block decodes to: runs, level parameters, counts),\n"
     "                   values (also every decoded value), bins (also every bin, with its\n"
     "                   context, state, MPS, range and offset). Needs the static mesh.\n"
     "  -o FILE          write the trace to FILE instead of standard output (nothing is written "
     "if\n"
     "                   parsing fails)\n"
     "  --max-frames N   refuse streams of more than N output frames (default 1048576)\n"
     "  --max-memory MB  refuse segments that need more than MB MiB to decode (default 16384)\n",
     cmd_trace},
    {"validate", "STREAM [--static-mesh M] [--json]",
     "Check that a stream conforms: every syntax rule, exact CABAC consumption, no trailing bytes "
     "and, "
     "with the static mesh, every decoding rule; each violation with rule id, element and byte "
     "offset.",
     "  --static-mesh M  the static mesh; default NAME.static.wrl beside NAME.famc (without one "
     "only\n"
     "                   the syntax is checked)\n"
     "  --json           the report as JSON\n"
     "  --max-frames N   refuse streams of more than N output frames (default 1048576)\n"
     "  --max-memory MB  refuse segments that need more than MB MiB to decode (default 16384)\n"
     "Exit code 0 only when the stream conforms.\n",
     cmd_validate},
    {"rewrite", "IN OUT",
     "Parse every segment of IN and write it back to OUT (byte-identical for a conforming stream).",
     "", cmd_rewrite},
    {"decode",
     "STREAM [--static-mesh M] [-o OUT] [--snr-layers N] [--spatial-layers N] "
     "[--temporal-layers N] [--lenient] [--frame-hashes]",
     "Decode a stream of any transform type bit-exactly as the reference decoder.",
     "  --static-mesh M   the static mesh (.wrl .off .obj .ply .drc); default NAME.static.wrl\n"
     "                    beside NAME.famc\n"
     "  -o OUT            OUT.txt: the canonical decoded text (../shared/conformance/README.md);\n"
     "                    OUT.gltf or OUT.glb: glTF 2.0 morph targets and their animation\n"
     "                    (positions, animated normals and colours: COLOR_0 targets, which\n"
     "                    glTF 2.0 allows but not every viewer plays);\n"
     "                    a pattern such as frames/f%04d.ply, or a folder (frame_%05d.EXT in it,\n"
     "                    EXT from --mesh-format, default ply): one mesh a frame. Nothing is\n"
     "                    left behind when decoding fails.\n"
     "  --snr-layers N    decode only the first N residual quality layers\n"
     "  --spatial-layers N  LD streams: output the level of detail of the first N spatial\n"
     "                    layers, with its own vertices and connectivity\n"
     "  --temporal-layers N  LD (transform 2) streams: decode and output only the frames of the\n"
     "                    N coarsest temporal levels (1: I and P frames; each B level adds one)\n"
     "  --lenient         go on after a rule violation where decoding is still defined, listing\n"
     "                    each one (default: reject the stream, naming the rule)\n"
     "  --frame-hashes    print 'frame F coords MD5 [normals MD5]' per frame (the MD5s of the\n"
     "                    reference symbol dumps)\n"
     "  --symbols FILE    write the intermediate arrays in the reference dump format\n"
     "  --max-frames N    refuse streams of more than N output frames (default 1048576)\n"
     "  --max-memory MB   refuse segments that need more than MB MiB to decode (default 16384)\n",
     cmd_decode},
    {"encode", "INPUT -o NAME.famc [--transform T] [--max-error E | --target-bpvf B] [options]",
     "Encode an animation: NAME.famc and its static mesh NAME.static.wrl (famc decode finds it).",
     "  INPUT                 a VRML animation (IndexedFaceSet + Coordinate/Normal/Color\n"
     "                        interpolators), a folder or printf pattern of .off/.obj/.ply "
     "frames,\n"
     "                        or a .pc2/.mdd point cache with --static-mesh\n"
     "  --static-mesh M       connectivity (and frame 0) for point caches\n"
     "  --static-format F     wrl (default) or drc: the static mesh file written beside the "
     "stream\n"
     "  --transform T         lift, dct (default), ld, lift+ld, dct+ld, or auto (the smallest\n"
     "                        stream, chosen per segment)\n"
     "  --max-error E         largest coordinate error allowed over all frames; E% = percent of\n"
     "                        the bounding-box diagonal. Chooses the quantisation.\n"
     "  --target-bpvf B       bits per vertex per frame to fit in (chooses the quantisation)\n"
     "  --segment-size N      keys per segment (default 64; 65 to 128 keys also in one\n"
     "                        segment, kept if smaller)\n"
     "  --clusters K|auto     motion clusters of the skinning model (default auto)\n"
     "  --partition FILE      the clusters given, one id per vertex and line\n"
     "  --ratio-weights R     fraction of vertices with explicit animation weights\n"
     "  --q-affine N          bits of the affine control points (default 12)\n"
     "  --q-coord N           bits of the coordinate residuals (LD: step = diagonal / 2^N);\n"
     "                        used without --max-error (default 10)\n"
     "  --q-normal N, --q-color N  bits of normal and colour residuals (default 8)\n"
     "  --normal-pred P       0 delta, 1 skinning (default), 2 tangent skinning, 3 per normal\n"
     "  --snr-layers N        frequency bands of the residuals; --snr-coded-layers N coded\n"
     "                        (default 0: every band coded, in the count, 1 to 16, that\n"
     "                        codes each unit smallest)\n"
     "  --ld-layers N         LD decomposition layers (1..16); --ld-coded-layers N coded\n"
     "  --ld-auto 0|1         transmit the decomposition\n"
     "  --ld-p N              an I frame every (N+1)(LD_B+1) frames (-1: only the first)\n"
     "  --ld-b N              B frames between anchors (N+1 a power of two; default 3)\n"
     "  --ld-pred P|auto      LD predictor 0..4, or chosen per frame (default)\n"
     "  --ref-args \"N1 .. N18\"  the reference encoder's 18 numbers, in its order (globalRMSE "
     "-1:\n"
     "                        the clusters from --partition); named options given too refine them\n"
     "  --reconstruction F    also write what the decoder will output (.txt, .wrl, .pc2, ...)\n"
     "  --threads N           threads (0: one per core); the stream does not depend on it\n"
     "  --quiet               no progress on stderr (there is none when stderr is not a "
     "terminal)\n",
     cmd_encode},
    {"metrics", "ORIGINAL DECODED [--static-mesh M] [--stream S] [--json] [--no-hausdorff]",
     "Measure a decoded animation against its original: max abs error, RMSE, KG error, "
     "per-frame Hausdorff distance, bits per vertex per frame.",
     "  ORIGINAL, DECODED  animations read_animation reads (.wrl .pc2 .mdd .txt, mesh folders or\n"
     "                   patterns); DECODED may also be a .famc stream, decoded in process\n"
     "  --static-mesh M  the static mesh of DECODED (default NAME.static.* beside it, else the\n"
     "                   original's mesh, for a stream, a point cache or the canonical .txt);\n"
     "                   ORIGINAL takes it when it has none beside it\n"
     "  --stream S       the stream, for bits per vertex per frame (8 bytes / (V F))\n"
     "  --json           the figures as JSON (keys max_abs_err, rmse, kg, hausdorff, bpvf, "
     "per_frame)\n"
     "  --per-frame      also print each frame's max error, RMSE and Hausdorff distance\n"
     "  --no-hausdorff   skip the surface distance (the slowest figure)\n"
     "  --threads N      threads (0: one per core)\n"
     "max_abs_err: max |a - b| over every frame, vertex and axis; rmse: sqrt of the mean over\n"
     "the VF vertex-frames of the squared Euclidean error |a - b|^2; both also relative to the\n"
     "original's frame-0 bounding-box diagonal; kg: 100 ||A - B|| / ||A - E(A)||, E(A) the "
     "per-frame\n"
     "centroid (Karni & Gotsman 2004); hausdorff: per frame, the larger one-sided max over the\n"
     "vertices of the distance to the other surface's triangles (the max over frames is shown).\n",
     cmd_metrics},
    {"bench",
     "rd|speed|decode [--shared DIR] [--case SUBSTR] [--runs N] [--json FILE] [--threads N]",
     "Benchmark against the reference software: rd, the compression table with its targets "
     "(exit 1 when one is missed); speed, the encoder's speed; decode, the decoder's.",
     "  rd               chicken, horse (../shared/data), dance, dog, handstand, eagle\n"
     "                   (../shared/conformance) in DCT, lifting and LD at the reference's max\n"
     "                   error, and chicken and horse with --transform auto; each stream decoded\n"
     "                   by this decoder and measured. Targets: bytes / reference <= 0.6 (DCT,\n"
     "                   lifting on chicken, horse), <= 0.85 (on the others and in LD); auto\n"
     "                   <= 0.5 x the smallest reference stream within the DCT reference's\n"
     "                   error; the max error never above the reference's. Also famc synth's\n"
     "                   cloth, waves, jelly and noise (2000 vertices x 64 frames, 500 x 128)\n"
     "                   in DCT, lifting and LD against `famc encode --ref-args` with the\n"
     "                   reference's numbers, at its max error: <= 0.8 (LD <= 0.85). And\n"
     "                   for the record, chicken's and horse's Draco per frame and meshopt\n"
     "                   morph targets at the DCT reference's error (no target)\n"
     "  speed            the encoder (in process) against the reference encoder's published\n"
     "                   timings: LD with its search (at the reference stream's error, or the\n"
     "                   error the reference's arguments reach) >= 1x and with --ref-args >= 5x\n"
     "                   on bigarm (decoded from bigarm_t1.famc), chicken, horse and a synthetic\n"
     "                   tube of 10k vertices x 175 frames (against samba's timing); DCT and\n"
     "                   lifting >= 20x; --transform auto <= 1.5x the slowest single mode; the\n"
     "                   time per vertex-frame at 3k, 10k, 50k vertices (tube, 64 frames)\n"
     "  decode           `famc decode STREAM -o X.txt` (this binary, whole process) on the bench\n"
     "                   streams and chicken's DCT and LD reference streams against the\n"
     "                   reference decoder (>= 15x); -o X.glb and --frame-hashes against the\n"
     "                   text (>= 1x); the peak memory against this decoder's before issue 15\n"
     "  --shared DIR     the shared material (default $FAMC_SHARED, else ../shared); when it is\n"
     "                   missing the bench prints 'skipped' and exits 0\n"
     "  --case SUBSTR    only the rows whose name holds SUBSTR (chicken_t1_q10, horse_ld, ...)\n"
     "  --runs N         speed, decode: time every row N times, print min / median / max\n"
     "  --json FILE      also write the rows as JSON\n"
     "  --threads N      encoder and decoder threads of rd and speed (0: one per core)\n",
     cmd_bench},
    {"synth", "NAME -o OUT.wrl [--frames F] [--vertices N] [--normals] [--colors] | --list",
     "Write a synthetic animation for famc encode: small, or of a size asked for (benchmarks).",
     "  NAME        blob (closed sphere, wobbling), flag (open sheet, waving), tube (closed,\n"
     "              three skinned bones bending), twist (open cylinder, twisting); without a\n"
     "              skeleton: cloth (open sheet hanging from two pins, billowing), waves\n"
     "              (open patch of water, Gerstner waves), jelly (closed ball, bouncing and\n"
     "              ringing), noise (closed sphere, boiling under gradient noise)\n"
     "  -o OUT      the animation: .wrl (VRML interpolators), or any format famc encode reads\n"
     "              (.pc2 .mdd .txt: with the static mesh beside it, STEM.static.wrl)\n"
     "  --frames F  keys (default 12)\n"
     "  --vertices N  about N vertices: the shape's grid refined alike in both directions\n"
     "              (default: the small shape of --list)\n"
     "  --normals   animated normals, one per vertex, from the deforming surface\n"
     "  --colors    animated colours, one per vertex\n"
     "  --list      list the shapes\n",
     cmd_synth},
    {"convert", "IN OUT [--static-mesh M] [--interpolation linear|step]",
     "Convert an animation between formats: .wrl .pc2 .mdd .txt, mesh frame patterns "
     "(.off .obj .ply .drc), and to glTF 2.0 (.gltf .glb, output only).",
     "  IN, OUT          .wrl, .pc2, .mdd, .txt, a pattern such as frames/f%04d.ply (IN may also\n"
     "                   be a folder of mesh files); OUT may be NAME.gltf (buffer embedded as\n"
     "                   base64) or NAME.glb: morph targets, one per key, and a weights animation\n"
     "                   (animated normals and colours too: COLOR_0 targets are valid glTF 2.0,\n"
     "                   but their support is optional for viewers)\n"
     "  --static-mesh M  connectivity and frame 0 of IN (point caches and text need it; default\n"
     "                   STEM.static.{wrl,obj,off,ply,drc} beside IN)\n"
     "  --interpolation  glTF: linear (default: blends neighbouring keys, as VRML does) or step\n"
     "A .pc2, .mdd or .txt OUT gets its static mesh beside it (STEM.static.wrl); a point cache\n"
     "drops animated normals and colours (with a warning).\n",
     cmd_convert},
    {"rd", "INPUT -o DIR [--static-mesh M] [--points N] [--modes LIST] [--no-draco] [--no-meshopt]",
     "Rate-distortion sweep: every transform mode at several max errors, Draco per frame and "
     "meshopt morph targets, measured (bpvf, max error, RMSE, KG); DIR/rd.csv and the plot "
     "DIR/rd.svg.",
     "  INPUT            an animation (any format famc convert reads)\n"
     "  -o DIR           where rd.csv and rd.svg go (made if missing)\n"
     "  --static-mesh M  connectivity and frame 0 of INPUT, when it holds none\n"
     "  --points N       max errors per mode, geometric from 0.005% to 2% of the bounding-box\n"
     "                   diagonal (default 7)\n"
     "  --modes LIST     comma-separated modes among lift, dct, ld, lift+ld, dct+ld (default all)\n"
     "  --draco-bits LO-HI  Draco quantisation bits of the baseline (default 8-14)\n"
     "  --no-draco       no Draco baseline\n"
     "  --no-meshopt     no meshopt baseline (glTF morph targets, one a frame, on a grid of\n"
     "                   twice each max error, coded as gltfpack -cc codes them:\n"
     "                   EXT_meshopt_compression's vertex codec)\n"
     "  --shared DIR     the reference material (default $FAMC_SHARED, else ../shared): the\n"
     "                   reference encoder's streams of INPUT (dance, dog, handstand, eagle) in\n"
     "                   conformance/cases.tsv are added as points\n"
     "  --threads N      encoder and decoder threads (0: one per core)\n",
     cmd_rd},
    {"inspect",
     "STREAM [--static-mesh M] [--original ANIM] [--level syntax|symbols] [--view-frames N] "
     "-o REPORT.html",
     "Write a stream analyser: one self-contained HTML page (summary, syntax tree and hex view, "
     "LD frames, validation findings, the decoded animation in 3D).",
     "  -o REPORT.html     the page (written whole or not at all); open it in a browser\n"
     "  --static-mesh M    the static mesh; default NAME.static.wrl beside NAME.famc (without\n"
     "                     one: no LD buffer contents, symbols or 3D view)\n"
     "  --original ANIM    the animation the stream was encoded from (.wrl .pc2 .mdd .txt,\n"
     "                     mesh frames; point caches take the static mesh): the per-vertex error\n"
     "                     heat map, the per-frame max error and RMSE, the KG error\n"
     "  --level L          syntax (default) or symbols: the CABAC blocks of the tree also expand\n"
     "                     to what they decode to (famc trace --level symbols; needs the mesh)\n"
     "  --view-frames N    keep at most N frames in the 3D view, evenly spaced (default all)\n"
     "  --threads N        decoder threads (0: one per core)\n"
     "  --max-frames N     decode no stream of more than N output frames (default 1048576)\n"
     "  --max-memory MB    decode no segment that needs more than MB MiB (default 16384); a\n"
     "                     limit reached is shown in the page as a finding\n"
     "The page shows an invalid or truncated stream up to the failure, marked. three.js is\n"
     "inlined from Debian's libjs-three (/usr/share/javascript/three, or $FAMC_THREE_DIR).\n",
     cmd_inspect},
    {"conform",
     "SUITE.xml [--decoder-cmd TEMPLATE] [--report md|json|junit FILE] [-j N] [--coverage FILE] "
     "[--generate]",
     "Run a conformance suite (conformance/README.md): SUCCESS, FAIL (with the first "
     "divergence), ERROR, NOT_SUPPORTED or TIMEOUT a case.",
     "  --decoder-cmd T   judge another decoder: a shell command with {stream} {mesh} {out}\n"
     "                    (the canonical decoded .txt it writes), optionally {trace} {options}\n"
     "                    {name}; default: the built-in decoder, in process\n"
     "  --report F FILE   write a report, F is md, json or junit (repeatable)\n"
     "  -j N              cases run at once (default: one per hardware thread)\n"
     "  --timeout S       seconds a case may take with --decoder-cmd (default: the suite's)\n"
     "  --case NAME       run only the cases whose name contains NAME (repeatable)\n"
     "  -q                print only the cases that are not SUCCESS\n"
     "  --coverage FILE   also measure the suite's coverage (famc coverage): FILE.md or FILE.json\n"
     "  --generate        fill the suite's expectations from the decoder's output (stream md5s,\n"
     "                    NAME.decoded.txt and NAME.trace.tsv beside the suite's base, errors\n"
     "                    of invalid cases); -o OUT.xml writes the suite elsewhere, --force\n"
     "                    overwrites expectation files that differ\n"
     "Exit code 0 when no case is FAIL, ERROR or TIMEOUT.\n",
     cmd_conform},
    {"coverage",
     "STREAM... | SUITE.xml [--static-mesh M] [--report md|json FILE] [--points] [--rules]",
     "Which syntax cases, decoding-process branches and CABAC contexts the streams reach: "
     "reached/reachable per category, the first stream reaching each point, the points never "
     "reached.",
     "  STREAM...        streams, each decoded with NAME.static.wrl beside it (or --static-mesh);\n"
     "                   without a mesh only the syntax is measured\n"
     "  SUITE.xml        the streams of a conformance suite's decode and encode cases\n"
     "  --report F FILE  write every point with its first stream, F is md or json (repeatable)\n"
     "  --points         also print every point with the first stream reaching it\n"
     "  --complete       exit 1 unless every reachable point is reached\n"
     "                   (a stream that cannot be read or decoded to its end is an error too;\n"
     "                   the points it reached before still count)\n"
     "  -j N             streams measured at once (default: one per hardware thread)\n"
     "  --rules          the rules of famc validate instead (codec/validate/rules.def): which\n"
     "                   stream breaks each, over the streams or a suite's invalid cases\n"
     "                   (conformance/suites/famc-streams.xml: streams/syntax/invalid);\n"
     "                   --complete: exit 1 unless every rule is broken by one\n"
     "The points no conforming stream can reach are listed with the reason\n"
     "(codec/coverage/unreachable.def) and left out of the reachable count.\n",
     cmd_coverage},
    {"demo", "[-o DIR]",
     "Write a small stream with the generated writer (DIR/demo.famc, DIR/demo.trace.tsv), then "
     "info and trace it.",
     "  -o DIR    where to write (default: famc-demo in the current directory)\n", cmd_demo},
};

void print_usage(FILE* out) {
  std::fprintf(out,
               "famc %s: MPEG-4 AFX FAMC bitstream toolkit\n\n"
               "usage: famc COMMAND [ARGS]\n\ncommands:\n",
               kVersion);
  for (const Command& c : kCommands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
  std::fprintf(out, "\n'famc COMMAND --help' describes one command.\n");
}

}  // namespace

void print_command_help(const Command& c, FILE* out) {
  std::fprintf(out, "usage: famc %s %s\n\n%s\n", c.name, c.synopsis, c.summary);
  if (*c.options) std::fprintf(out, "\noptions:\n%s", c.options);
}

int usage_error(const Command& c, const std::string& what) {
  std::fprintf(stderr, "famc %s: %s\n", c.name, what.c_str());
  std::fprintf(stderr, "usage: famc %s %s\n", c.name, c.synopsis);
  return 2;
}

int report(const Status& st, const std::string& context) {
  // The library's errors about a file begin with its name ("X.txt:12: ...", "X.txt: ..."):
  // the context is left out then, so that the file is named once.
  const std::string& m = st.message();
  const bool named = !context.empty() && m.size() > context.size() &&
                     m.compare(0, context.size(), context) == 0 && m[context.size()] == ':';
  if (named)
    std::fprintf(stderr, "famc: %s (%s)\n", m.c_str(), status_code_name(st.code()));
  else
    std::fprintf(stderr, "famc: %s: %s (%s)\n", context.c_str(), m.c_str(),
                 status_code_name(st.code()));
  return 1;
}

bool parse_args(const Command& c, int argc, char** argv,
                const std::vector<std::string>& value_options, Args& out, int& exit_code) {
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      print_command_help(c, stdout);
      exit_code = 0;
      return false;
    }
    if (a.size() > 1 && a[0] == '-') {
      bool known = false;
      for (const std::string& o : value_options) known = known || o == a;
      if (!known) {
        exit_code = usage_error(c, "unknown option '" + a + "'");
        return false;
      }
      if (i + 1 >= argc) {
        exit_code = usage_error(c, "option '" + a + "' needs a value");
        return false;
      }
      out.options[a] = argv[++i];
      continue;
    }
    out.positional.push_back(a);
  }
  return true;
}

}  // namespace famc::cli

int main(int argc, char** argv) {
  using namespace famc::cli;
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") {
    if (cmd == "help" && argc > 2) {
      for (const Command& c : kCommands)
        if (argv[2] == std::string(c.name)) {
          print_command_help(c, stdout);
          return 0;
        }
    }
    print_usage(stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("famc %s\n", kVersion);
    return 0;
  }
  // The encoder's searches allocate and free buffers of frames x vertices again and again;
  // from fresh pages each time (glibc maps blocks of more than 32 MB anew, and gives freed
  // heap tops back) they cost more in page faults than in use. Kept in the heap instead.
  // Only for the encoding commands: the decoder's peak memory stays as it is.
  if (cmd == "encode" || cmd == "bench" || cmd == "rd") {
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
  }
  // Past the file size limit (ulimit -f) a write should fail, so that the command reports it
  // and removes its temporary file, rather than kill the process and leave the file behind.
  ::signal(SIGXFSZ, SIG_IGN);
  // Interrupted (Ctrl-C, SIGTERM, a closed terminal), the output being written is removed.
  famc::remove_temporary_files_on_interrupt();
  for (const Command& c : kCommands)
    if (cmd == c.name) return c.run(c, argc - 2, argv + 2);
  std::fprintf(stderr, "famc: unknown command '%s'\n\n", cmd.c_str());
  print_usage(stderr);
  return 2;
}
