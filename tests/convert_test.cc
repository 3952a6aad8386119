// famc convert and famc rd on the command line: round trips through every animation format
// keep every value and the connectivity; read errors name the file and the place; the rate-
// distortion sweep writes its CSV and a well-formed SVG with one curve per mode.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "codec/mesh/animation_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

class ConvertTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "famc_convert_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  CliRun famc(const std::string& args) const {
    const std::string out = path("stdout"), err = path("stderr");
    const std::string cmd = std::string(FAMC_CLI) + " " + args + " >" + out + " 2>" + err;
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = test::read_text(out);
    r.err = test::read_text(err);
    return r;
  }

  std::string dir_;
};

::testing::AssertionResult same_values(const std::vector<float>& a, const std::vector<float>& b,
                                       const char* what) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << what << ": " << a.size() << " vs " << b.size();
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0)
      return ::testing::AssertionFailure() << what << " [" << i << "]: " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

// Every format on the way holds float32 values exactly (text with 9 digits, binary as is,
// Draco without quantisation), so the chain must give every value back bit for bit.
TEST_F(ConvertTest, ChainThroughEveryFormatKeepsEveryValue) {
  struct Chain {
    const char* shape;
    const char* flags;
    std::vector<std::string> steps;
  };
  const Chain chains[] = {
      {"flag",
       "",
       {"a.wrl", "b.pc2", "c.mdd", "d.txt", "e%03d.off", "f%03d.obj", "g%03d.ply", "h%03d.drc",
        "i%03d.wrl", "j.wrl"}},
      {"tube",
       "--normals --colors",
       {"a.wrl", "b.txt", "c%03d.ply", "d%03d.drc", "e%03d.obj", "f%03d.off", "g.wrl"}},
  };
  for (const Chain& c : chains) {
    SCOPED_TRACE(c.shape);
    const std::string first = path(std::string(c.shape) + "_" + c.steps[0]);
    ASSERT_EQ(famc("synth " + std::string(c.shape) + " -o " + first + " " + c.flags).exit_code, 0);
    auto original = read_animation(first);
    ASSERT_TRUE(original.ok()) << original.status().message();
    std::string from = first;
    for (size_t i = 1; i < c.steps.size(); ++i) {
      const std::string to = path(std::string(c.shape) + "_" + c.steps[i]);
      const CliRun r = famc("convert " + from + " " + to);
      ASSERT_EQ(r.exit_code, 0) << from << " -> " << to << ": " << r.err;
      EXPECT_NE(r.out.find(std::to_string(original->frames) + " frames"), std::string::npos)
          << r.out;
      auto b = read_animation(to);
      ASSERT_TRUE(b.ok()) << b.status().message();
      EXPECT_EQ(b->frames, original->frames) << to;
      EXPECT_TRUE(same_values(b->coords, original->coords, "coords")) << to;
      EXPECT_TRUE(same_values(b->normals, original->normals, "normals")) << to;
      EXPECT_TRUE(same_values(b->colors, original->colors, "colors")) << to;
      EXPECT_EQ(b->mesh.faces, original->mesh.faces) << to;
      EXPECT_EQ(b->mesh.coords.size(), original->mesh.coords.size()) << to;
      from = to;
    }
    // And out to glTF, in both containers.
    for (const char* ext : {".gltf", ".glb"}) {
      const std::string to = path(std::string(c.shape) + ext);
      const CliRun r = famc("convert " + from + " " + to + " --interpolation step");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::string head = test::read_text(to).substr(0, 4);
      EXPECT_EQ(head, ext == std::string(".glb") ? "glTF" : "{\"as");
    }
  }
}

TEST_F(ConvertTest, PointCacheDropsAnimatedNormalsWithAWarning) {
  ASSERT_EQ(famc("synth blob -o " + path("blob.wrl") + " --normals --frames 4").exit_code, 0);
  const CliRun r = famc("convert " + path("blob.wrl") + " " + path("blob.pc2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("dropped"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(path("blob.static.wrl")));
  auto a = read_animation(path("blob.wrl"));
  auto b = read_animation(path("blob.pc2"));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(same_values(a->coords, b->coords, "coords"));
  EXPECT_TRUE(b->normals.empty());
}

TEST_F(ConvertTest, ErrorsNameTheFileAndThePlace) {
  ASSERT_EQ(famc("synth flag -o " + path("f.txt") + " --frames 3").exit_code, 0);
  // A garbled number on line 3 of the text.
  std::string text = test::read_text(path("f.txt"));
  size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  text.replace(line3, 1, "x");
  std::ofstream(path("g.txt")) << text;
  fs::copy_file(path("f.static.wrl"), path("g.static.wrl"));
  CliRun r = famc("convert " + path("g.txt") + " " + path("g.wrl"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(path("g.txt") + ":3"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("g.wrl")));
  // A point cache cut short: the byte offset.
  ASSERT_EQ(famc("convert " + path("f.txt") + " " + path("f.pc2")).exit_code, 0);
  fs::resize_file(path("f.pc2"), fs::file_size(path("f.pc2")) - 5);
  r = famc("convert " + path("f.pc2") + " " + path("h.wrl"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("byte"), std::string::npos) << r.err;
  // No static mesh for a point cache.
  fs::remove(path("f.static.wrl"));
  r = famc("convert " + path("f.pc2") + " " + path("h.wrl"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("static mesh"), std::string::npos) << r.err;
  // Usage errors.
  EXPECT_EQ(famc("convert " + path("f.txt")).exit_code, 2);
  EXPECT_EQ(famc("convert " + path("f.txt") + " " + path("x.stl")).exit_code, 2);
  EXPECT_EQ(famc("convert a.wrl b.gltf --interpolation cubic").exit_code, 2);
}

// A tiny sweep: the CSV's columns and rows, and an SVG that parses, with one path per curve.
TEST_F(ConvertTest, RateDistortionSweepWritesCsvAndSvg) {
  ASSERT_EQ(famc("synth flag -o " + path("flag.wrl") + " --frames 4").exit_code, 0);
  const CliRun r = famc("rd " + path("flag.wrl") + " -o " + path("rd") +
                        " --points 2 --modes dct,ld --draco-bits 8-9 --shared " + path("none"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream csv(test::read_text(path("rd/rd.csv")));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, "mode,parameter,bytes,bpvf,max_error,rmse,kg");
  std::map<std::string, int> rows;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 7u) << line;
    ++rows[cells[0]];
    EXPECT_GT(std::stod(cells[2]), 0) << line;
    EXPECT_GT(std::stod(cells[3]), 0) << line;
    EXPECT_GE(std::stod(cells[6]), 0) << line;
  }
  EXPECT_EQ(rows,
            (std::map<std::string, int>{{"dct", 2}, {"ld", 2}, {"draco", 2}, {"meshopt", 2}}));

  pugi::xml_document svg;
  ASSERT_TRUE(svg.load_file(path("rd/rd.svg").c_str())) << "not well-formed XML";
  const pugi::xml_node root = svg.child("svg");
  ASSERT_TRUE(root);
  std::vector<std::string> curves;
  for (const pugi::xpath_node& n : root.select_nodes("//path"))
    curves.push_back(n.node().attribute("data-series").value());
  EXPECT_EQ(curves, (std::vector<std::string>{"dct", "ld", "draco", "meshopt"}));
  EXPECT_GE(root.select_nodes("//circle").size(), 8u);  // a marker per point
  EXPECT_GE(root.select_nodes("//text").size(), 8u);    // title, axis labels, ticks, legend

  EXPECT_EQ(famc("rd " + path("flag.wrl")).exit_code, 2);
  EXPECT_EQ(famc("rd " + path("flag.wrl") + " -o " + path("rd") + " --modes dtc").exit_code, 2);
}

}  // namespace
}  // namespace famc
