// The famc command line as a user meets it: exit codes, messages on stderr, and no output
// file left behind by a failed command.

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "tests/test_util.h"

namespace famc {
namespace {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string temp_dir() {
  static const std::string dir = [] {
    char pattern[] = "/tmp/famc-cli-XXXXXX";
    const char* d = ::mkdtemp(pattern);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

// `shell_prefix`: commands run first in the same shell ("ulimit -f 1; ").
CliRun famc(const std::string& args, const std::string& shell_prefix = "") {
  const std::string out = temp_dir() + "/stdout", err = temp_dir() + "/stderr";
  const std::string cmd =
      shell_prefix + std::string(FAMC_CLI) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::read_text(out);
  r.err = test::read_text(err);
  return r;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

void write(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

TEST(Cli, HelpAndUsage) {
  EXPECT_EQ(famc("--help").exit_code, 0);
  const CliRun none = famc("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("usage: famc COMMAND"), std::string::npos);
  EXPECT_EQ(famc("frobnicate").exit_code, 2);
  const CliRun trace_help = famc("trace --help");
  EXPECT_EQ(trace_help.exit_code, 0);
  EXPECT_NE(trace_help.out.find("--level"), std::string::npos);
  EXPECT_EQ(famc("trace").exit_code, 2);
  EXPECT_EQ(famc("trace a b").exit_code, 2);
  EXPECT_EQ(famc("trace x.famc --level loud").exit_code, 2);
}

TEST(Cli, DemoThenInfoTraceRewrite) {
  const std::string dir = temp_dir() + "/demo";
  const CliRun demo = famc("demo -o " + dir);
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_NE(demo.out.find("== famc info"), std::string::npos);
  const std::string stream = dir + "/demo.famc";
  EXPECT_EQ(famc("info " + stream).exit_code, 0);
  const CliRun trace = famc("trace " + stream);
  ASSERT_EQ(trace.exit_code, 0) << trace.err;
  EXPECT_EQ(trace.out, test::read_text(dir + "/demo.trace.tsv"));
  EXPECT_EQ(famc("trace " + stream + " --level bins").exit_code, 0);
  ASSERT_EQ(famc("rewrite " + stream + " " + dir + "/again.famc").exit_code, 0);
  EXPECT_EQ(test::read_bytes(dir + "/again.famc"), test::read_bytes(stream));
}

TEST(Cli, BrokenStreamsFailCleanlyAndLeaveNoOutput) {
  const std::string dir = temp_dir() + "/broken";
  ASSERT_EQ(famc("demo -o " + dir).exit_code, 0);
  auto bytes = test::read_bytes(dir + "/demo.famc");
  ASSERT_GT(bytes.size(), 100u);
  bytes.resize(100);
  const std::string cut = dir + "/cut.famc";
  write(cut, bytes);
  const CliRun trace =
      famc("trace " + cut + " --static-mesh " + dir + "/demo.static.wrl -o " + dir + "/cut.tsv");
  EXPECT_EQ(trace.exit_code, 1);
  EXPECT_NE(trace.err.find("truncated stream"), std::string::npos) << trace.err;
  EXPECT_FALSE(exists(dir + "/cut.tsv"));
  const CliRun rewrite = famc("rewrite " + cut + " " + dir + "/cut-again.famc");
  EXPECT_EQ(rewrite.exit_code, 1);
  EXPECT_FALSE(exists(dir + "/cut-again.famc"));
  const CliRun info = famc("info " + cut);
  EXPECT_EQ(info.exit_code, 1);
  EXPECT_NE(info.err.find("animationSegmentSize at byte 4"), std::string::npos) << info.err;
  // Standard output still shows the trace up to where parsing stopped.
  const CliRun partial = famc("trace " + cut);
  EXPECT_EQ(partial.exit_code, 1);
  EXPECT_NE(partial.out.find("startCode\t0x000001F0"), std::string::npos);
  EXPECT_EQ(famc("trace " + dir + "/missing.famc").exit_code, 1);
}

TEST(Cli, SymbolLevelsNeedTheStaticMesh) {
  const std::string dir = temp_dir() + "/nomesh";
  ASSERT_EQ(famc("demo -o " + dir).exit_code, 0);
  ASSERT_EQ(std::rename((dir + "/demo.static.wrl").c_str(), (dir + "/elsewhere.wrl").c_str()), 0);
  const CliRun r = famc("trace " + dir + "/demo.famc --level symbols");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("give --static-mesh"), std::string::npos) << r.err;
  const CliRun plain = famc("trace " + dir + "/demo.famc");
  EXPECT_EQ(plain.exit_code, 0);
  EXPECT_NE(plain.err.find("LD frame buffer(s) left unparsed"), std::string::npos) << plain.err;
  EXPECT_EQ(
      famc("trace " + dir + "/demo.famc --level symbols --static-mesh " + dir + "/elsewhere.wrl")
          .exit_code,
      0);
}

// What a folder holds, one name a line in order: what a failed command left behind.
std::string listing(const std::string& dir) {
  std::vector<std::string> entries;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) entries.push_back(e->d_name);
    ::closedir(d);
  }
  std::sort(entries.begin(), entries.end());
  std::string names;
  for (const std::string& e : entries) names += e + "\n";
  return names;
}

// Past the file size limit (ulimit -f, 512-byte blocks in /bin/sh) every write of a command
// fails: it says so, exits 1 and leaves neither its output nor a temporary file behind.
TEST(Cli, FailedWritesLeaveNoOutput) {
  const std::string dir = temp_dir() + "/full";
  ASSERT_EQ(famc("demo -o " + dir).exit_code, 0);
  const std::string in = dir + "/demo.famc", mesh = " --static-mesh " + dir + "/demo.static.wrl";
  ASSERT_EQ(famc("decode " + in + mesh + " -o " + dir + "/frame_%02d.obj").exit_code, 0);
  const std::string out = dir + "/out";
  ASSERT_EQ(::mkdir(out.c_str(), 0755), 0);
  const std::string commands[] = {
      "decode " + in + mesh + " -o " + out + "/demo.txt",
      "decode " + in + mesh + " -o " + out + "/demo.glb",
      "decode " + in + mesh + " -o " + out + "/frame_%02d.off",
      "trace " + in + mesh + " --level bins -o " + out + "/demo.tsv",
      "rewrite " + in + " " + out + "/demo.famc",
      "encode " + dir + "/frame_%02d.obj -o " + out + "/again.famc --max-error 1%",
  };
  for (const std::string& args : commands) {
    const CliRun r = famc(args, "ulimit -f 1; ");
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("cannot write"), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(listing(out), "") << args;
  }
}

// Interrupted while it writes (Ctrl-C, SIGTERM), famc removes the temporary file it was
// writing and still ends as killed by the signal: no partial output is left behind.
TEST(Cli, InterruptedDecodeLeavesNoOutput) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared: no stream that takes long enough to decode";
  const std::string stream = shared + "/bench/bigarm_t2_L3.famc";
  const std::string mesh = shared + "/bench/bigarm.static.wrl";
  const std::string dir = temp_dir() + "/interrupt";
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  const std::string out = dir + "/out.txt";
  for (int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::execl(FAMC_CLI, "famc", "decode", stream.c_str(), "--static-mesh", mesh.c_str(), "-o",
              out.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Interrupts it once its temporary file is there.
    int status = 0;
    bool writing = false, ended = false;
    for (int i = 0; i < 100000 && !writing && !ended; ++i) {
      writing = listing(dir).find("out.txt.famc-tmp-") != std::string::npos;
      ended = !writing && ::waitpid(pid, &status, WNOHANG) == pid;
      if (!writing && !ended) ::usleep(100);
    }
    if (!ended) {
      ::kill(pid, sig);
      ::waitpid(pid, &status, 0);
    }
    if (ended || (WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      ::unlink(out.c_str());
      GTEST_SKIP() << "the decode ended before it could be interrupted";
    }
    ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ": status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(listing(dir), "") << "signal " << sig;
  }
}

// Decodes `stream` into a pipe made at `fifo`, read into `copy`; the pipe must stay one.
void decode_through_a_pipe(const std::string& stream, const std::string& fifo,
                           const std::string& copy) {
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const CliRun r = famc("decode " + stream + " -o " + fifo + "; wait",
                        "timeout 60 cat " + fifo + " >" + copy + " & ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

// A pipe named as the output is written through, not replaced by a regular file (nor would
// /dev/null be).
TEST(Cli, DecodeWritesThroughAPipe) {
  const std::string dir = temp_dir() + "/pipe";
  ASSERT_EQ(famc("demo -o " + dir).exit_code, 0);
  const std::string copy = dir + "/copy.txt";
  ASSERT_NO_FATAL_FAILURE(decode_through_a_pipe(dir + "/demo.famc", dir + "/pipe.txt", copy));
  EXPECT_EQ(test::read_text(copy), test::read_text(dir + "/demo.decoded.txt"));
  EXPECT_EQ(listing(dir),
            "copy.txt\ndemo.decoded.txt\ndemo.famc\ndemo.static.wrl\ndemo.trace.tsv\n"
            "invalid\npipe.txt\n");
}

// The same for a GLB (one the decoder would otherwise write as it decodes, in place): what
// comes through the pipe is the file a regular output gets.
TEST(Cli, DecodeWritesAGlbThroughAPipe) {
  const std::string dir = temp_dir() + "/glb-pipe";
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/a").c_str(), 0755);
  ::mkdir((dir + "/b").c_str(), 0755);
  const std::string stream = std::string(FAMC_SOURCE_DIR) + "/streams/encoded/tube-dct-ld.famc";
  const std::string copy = dir + "/copy.glb";
  ASSERT_NO_FATAL_FAILURE(decode_through_a_pipe(stream, dir + "/a/out.glb", copy));
  ASSERT_EQ(famc("decode " + stream + " -o " + dir + "/b/out.glb").exit_code, 0);
  EXPECT_EQ(test::read_bytes(copy), test::read_bytes(dir + "/b/out.glb"));
  EXPECT_EQ(listing(dir + "/a"), "out.glb\n");
}

TEST(Cli, EncodeThenDecodeGivesTheEncodersReconstruction) {
  const std::string dir = temp_dir() + "/encode";
  ::mkdir(dir.c_str(), 0755);
  ASSERT_EQ(famc("synth tube -o " + dir + "/tube.wrl --frames 10 --normals").exit_code, 0);
  for (const char* mode : {"lift", "dct", "ld", "lift+ld", "dct+ld"}) {
    std::string stem = mode;
    for (char& ch : stem)
      if (ch == '+') ch = '_';
    const std::string name = dir + "/tube_" + stem;
    const CliRun enc =
        famc("encode " + dir + "/tube.wrl -o " + name + ".famc --transform " + mode +
             " --max-error 0.5% --segment-size 6 --reconstruction " + name + ".rec.txt");
    ASSERT_EQ(enc.exit_code, 0) << enc.err;
    EXPECT_NE(enc.out.find(std::string(mode) + ","), std::string::npos) << enc.out;
    EXPECT_TRUE(exists(name + ".static.wrl"));
    // famc decode finds NAME.static.wrl beside NAME.famc.
    ASSERT_EQ(famc("decode " + name + ".famc -o " + name + ".dec.txt").exit_code, 0);
    EXPECT_EQ(test::read_text(name + ".rec.txt"), test::read_text(name + ".dec.txt")) << mode;
    EXPECT_EQ(famc("validate " + name + ".famc").exit_code, 0) << mode;
  }
  // Draco static mesh, reference arguments.
  const CliRun drc = famc("encode " + dir + "/tube.wrl -o " + dir + "/ref --static-format drc " +
                          "--ref-args \"64 1 0 1.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1\"");
  ASSERT_EQ(drc.exit_code, 0) << drc.err;
  EXPECT_TRUE(exists(dir + "/ref.static.drc"));
  EXPECT_EQ(famc("decode " + dir + "/ref.famc --static-mesh " + dir + "/ref.static.drc -o " + dir +
                 "/ref.txt")
                .exit_code,
            0);
}

TEST(Cli, EncodeRefusesBadOptionsAndLeavesNothingBehind) {
  const std::string dir = temp_dir() + "/encode-bad";
  ::mkdir(dir.c_str(), 0755);
  ASSERT_EQ(famc("synth flag -o " + dir + "/flag.wrl --frames 6").exit_code, 0);
  const std::string in = dir + "/flag.wrl";
  for (const char* bad : {"--transform wavelet", "--max-error -1", "--clusters 0",
                          "--ref-args \"1 2 3\"", "--ld-b 99", "--max-error 1 --target-bpvf 2"}) {
    const CliRun r = famc("encode " + in + " -o " + dir + "/x.famc " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_FALSE(exists(dir + "/x.famc")) << bad;
  }
  const CliRun missing = famc("encode " + dir + "/none.wrl -o " + dir + "/x.famc");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.wrl"), std::string::npos) << missing.err;
  // An output folder that does not exist: an error, and no static mesh left either.
  const CliRun nowhere = famc("encode " + in + " -o " + dir + "/no/such/dir/x.famc");
  EXPECT_EQ(nowhere.exit_code, 1);
  EXPECT_FALSE(exists(dir + "/no/such/dir/x.static.wrl"));
  // A partition file with a bad line names it.
  write(dir + "/part.txt", {'0', '\n', 'x', '\n'});
  const CliRun part =
      famc("encode " + in + " -o " + dir + "/p.famc --partition " + dir + "/part.txt");
  EXPECT_EQ(part.exit_code, 1);
  EXPECT_NE(part.err.find("part.txt:2"), std::string::npos) << part.err;
  EXPECT_FALSE(exists(dir + "/p.famc"));
}

// Decoded animated colours reach the glTF file: the base COLOR_0 and one COLOR_0 morph target
// a frame (the JSON itself is checked in gltf_test).
TEST(Cli, DecodeToGltfKeepsAnimatedColours) {
  const std::string dir = temp_dir() + "/gltf-colours";
  ::mkdir(dir.c_str(), 0755);
  ASSERT_EQ(famc("synth blob -o " + dir + "/c.wrl --frames 6 --colors").exit_code, 0);
  const CliRun enc = famc("encode " + dir + "/c.wrl -o " + dir + "/c.famc --max-error 1%");
  ASSERT_EQ(enc.exit_code, 0) << enc.err;
  for (const char* out : {"/dec.gltf", "/conv.gltf"}) {
    const CliRun r = std::string(out) == "/dec.gltf"
                         ? famc("decode " + dir + "/c.famc -o " + dir + out)
                         : famc("convert " + dir + "/c.wrl " + dir + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string json = test::read_text(dir + out);
    size_t count = 0;
    for (size_t at = json.find("\"COLOR_0\""); at != std::string::npos;
         at = json.find("\"COLOR_0\"", at + 1))
      ++count;
    EXPECT_EQ(count, 7u) << out;
  }
}

// famc: PATH: ... (code), the file named once, whatever the command passes as context.
TEST(Cli, ReadErrorsNameTheFileOnce) {
  const std::string dir = temp_dir() + "/once";
  ::mkdir(dir.c_str(), 0755);
  ASSERT_EQ(famc("synth flag -o " + dir + "/flag.wrl --frames 4").exit_code, 0);
  write(dir + "/short.txt", {'f', 'r', 'a', 'm', 'e', 's', ' ', '1', '\n'});
  const std::string flag = dir + "/flag.wrl";
  const struct {
    std::string args, file;
  } cases[] = {
      {"metrics " + flag + " " + dir + "/none.txt", dir + "/none.txt"},
      {"metrics " + dir + "/none.wrl " + flag, dir + "/none.wrl"},
      {"metrics " + flag + " " + dir + "/short.txt", dir + "/short.txt"},
      {"metrics " + flag + " " + dir + "/f%d%d.off", dir + "/f%d%d.off"},
      {"metrics " + flag + " " + dir + "/none.famc", dir + "/none.famc"},
      {"convert " + dir + "/short.txt " + dir + "/x.wrl --static-mesh " + flag, dir + "/short.txt"},
      {"encode " + dir + "/none.wrl -o " + dir + "/x.famc", dir + "/none.wrl"},
      {"synth flag -o " + dir + "/no/such/x.wrl", dir + "/no/such/x.wrl"},
      {"decode " + dir + "/none.famc -o " + dir + "/x.txt", dir + "/none.famc"},
      {"info " + dir + "/none.famc", dir + "/none.famc"},
  };
  for (const auto& c : cases) {
    const CliRun r = famc(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;
    const size_t at = r.err.find(c.file);
    ASSERT_NE(at, std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.find(c.file, at + 1), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("famc: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace famc

namespace famc {
namespace {

TEST(CliCoverage, StreamsSuitesReportsAndExitCodes) {
  const std::string dir = std::string(FAMC_SOURCE_DIR) + "/streams/coverage/";
  const std::string suite = std::string(FAMC_SOURCE_DIR) + "/conformance/suites/famc-coverage.xml";
  // One stream: its mesh found beside it; points never reached are listed; exit 0 ...
  const CliRun one = famc("coverage " + dir + "ld-frames.famc");
  EXPECT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("1 decoded with their static mesh"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("never reached"), std::string::npos);
  // ... unless --complete asks for every reachable point.
  EXPECT_EQ(famc("coverage " + dir + "ld-frames.famc --complete").exit_code, 1);
  // The suite reaches them all; the reports are written whole.
  const std::string md = temp_dir() + "/coverage.md", json = temp_dir() + "/coverage.json";
  const CliRun all = famc("coverage " + suite + " --complete --report md " + md +
                          " --report json " + json + " --points");
  EXPECT_EQ(all.exit_code, 0) << all.out << all.err;
  EXPECT_NE(all.out.find("every reachable point reached"), std::string::npos);
  EXPECT_NE(test::read_text(md).find("| syntax |"), std::string::npos);
  EXPECT_NE(test::read_text(json).find("\"complete\": true"), std::string::npos);
  // Usage errors.
  EXPECT_EQ(famc("coverage").exit_code, 2);
  EXPECT_EQ(famc("coverage " + suite + " --report xml x.xml").exit_code, 2);
  const CliRun missing = famc("coverage " + dir + "no-such.famc");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no-such.famc"), std::string::npos) << missing.err;
  // famc conform writes the same report beside a run.
  const std::string beside = temp_dir() + "/conform-coverage.json";
  const CliRun conform = famc("conform " + suite + " -q --coverage " + beside);
  EXPECT_EQ(conform.exit_code, 0) << conform.err;
  EXPECT_NE(test::read_text(beside).find("\"complete\": true"), std::string::npos);
  EXPECT_EQ(famc("conform " + suite + " --coverage out.txt").exit_code, 2);
}

TEST(CliCoverage, RulesListTheStreamBreakingEach) {
  const std::string streams = std::string(FAMC_SOURCE_DIR) + "/conformance/suites/famc-streams.xml";
  const std::string json = temp_dir() + "/rules.json";
  const CliRun all = famc("coverage --rules " + streams + " --complete --report json " + json);
  EXPECT_EQ(all.exit_code, 0) << all.out << all.err;
  EXPECT_NE(all.out.find("partition.cluster-id"), std::string::npos);
  EXPECT_EQ(all.out.find("NEVER BROKEN"), std::string::npos) << all.out;
  EXPECT_NE(test::read_text(json).find("\"complete\": true"), std::string::npos);
  // One invalid stream breaks one rule: the others are reported never broken.
  const CliRun one = famc("coverage --rules " + std::string(FAMC_SOURCE_DIR) +
                          "/streams/syntax/invalid/truncated.famc --static-mesh " +
                          FAMC_SOURCE_DIR + "/streams/syntax/demo.static.wrl --complete");
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_NE(one.out.find("NEVER BROKEN"), std::string::npos);
}

}  // namespace
}  // namespace famc
