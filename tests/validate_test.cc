// famc validate's checks: every reference stream conforms; every invalid stream of the
// project's regression suite (streams/syntax/invalid, made by `famc demo -o streams/syntax`)
// is rejected with the rule, element and byte offset it was made to break.

#include <gtest/gtest.h>

#include "codec/demo_stream.h"
#include "codec/invalid_streams.h"
#include "codec/mesh/mesh_io.h"
#include "codec/validate/validator.h"
#include "tests/test_util.h"

namespace famc {
namespace {

const std::string kInvalidDir = test::invalid_dir();

TEST(Validate, EveryInvalidStreamBreaksItsRule) {
  const auto cases = test::invalid_cases();
  ASSERT_GE(cases.size(), 8u) << "regenerate with: famc demo -o streams/syntax";
  for (const test::InvalidCase& e : cases) {
    SCOPED_TRACE(e.stream);
    const auto bytes = test::read_bytes(kInvalidDir + e.stream);
    ASSERT_FALSE(bytes.empty());
    auto mesh = read_static_mesh(kInvalidDir + e.mesh);
    ASSERT_TRUE(mesh.ok()) << mesh.status().message();
    const ValidationReport r = validate_stream(bytes.data(), bytes.size(), &*mesh);
    ASSERT_FALSE(r.conforms());
    EXPECT_EQ(r.violations[0].rule, e.rule) << r.violations[0].message;
    EXPECT_EQ(r.violations[0].element, e.element) << r.violations[0].message;
    EXPECT_EQ(r.violations[0].byte_offset, e.offset) << r.violations[0].message;
  }
}

TEST(Validate, TheRegressionSuiteIsWhatTheCodeMakes) {
  auto made = make_invalid_streams();
  ASSERT_TRUE(made.ok()) << made.status().message();
  const auto cases = test::invalid_cases();
  ASSERT_EQ(made->streams.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    const InvalidStream& m = made->streams[i];
    EXPECT_EQ(m.name + ".famc", cases[i].stream);
    EXPECT_EQ(m.bytes, test::read_bytes(kInvalidDir + cases[i].stream)) << cases[i].stream;
    EXPECT_EQ(m.mesh.empty() ? "../demo.static.wrl" : m.mesh, cases[i].mesh);
    EXPECT_EQ(m.rule, cases[i].rule);
    EXPECT_EQ(m.element, cases[i].element);
    EXPECT_EQ(m.byte_offset, cases[i].offset);
  }
  for (const InvalidMesh& m : made->meshes) {
    auto written = read_static_mesh(kInvalidDir + m.name);
    ASSERT_TRUE(written.ok()) << written.status().message();
    EXPECT_EQ(written->num_vertices(), m.mesh.num_vertices()) << m.name;
    EXPECT_EQ(written->num_normals(), m.mesh.num_normals()) << m.name;
    EXPECT_EQ(written->num_colors(), m.mesh.num_colors()) << m.name;
  }
}

TEST(Validate, TheDemoConformsAndWithoutMeshOnlyTheSyntaxIsChecked) {
  auto bytes = write_demo_stream();
  ASSERT_TRUE(bytes.ok());
  const StaticMesh mesh = make_demo_mesh();
  const ValidationReport full = validate_stream(bytes->data(), bytes->size(), &mesh);
  EXPECT_TRUE(full.conforms()) << full.violations[0].message;
  EXPECT_TRUE(full.mesh_checked);
  EXPECT_EQ(full.segments, 2u);
  const ValidationReport syntax = validate_stream(bytes->data(), bytes->size(), nullptr);
  EXPECT_TRUE(syntax.conforms());
  EXPECT_FALSE(syntax.mesh_checked);
  const std::string json = validation_json("demo.famc", full);
  EXPECT_NE(json.find("\"conforms\": true"), std::string::npos) << json;
}

class ReferenceValidates : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceValidates, Conforms) {
  const std::string& path = GetParam();
  const auto bytes = test::read_bytes(path);
  const std::string base = path.substr(0, path.size() - 5);
  auto mesh = read_static_mesh(base + ".static.wrl");
  if (!mesh.ok()) {  // the bench and data folders name the mesh after the model
    const std::string dir = path.substr(0, path.find_last_of('/') + 1);
    const std::string name = test::stem(path);
    mesh = read_static_mesh(dir + name.substr(0, name.find('_')) + ".static.wrl");
  }
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  const ValidationReport r = validate_stream(bytes.data(), bytes.size(), &*mesh);
  EXPECT_TRUE(r.conforms()) << r.violations[0].message;
  EXPECT_TRUE(r.mesh_checked);
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ReferenceValidates);
INSTANTIATE_TEST_SUITE_P(Shared, ReferenceValidates, ::testing::ValuesIn(test::reference_streams()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string s = test::stem(i.param);
                           for (char& c : s)
                             if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
}  // namespace famc
