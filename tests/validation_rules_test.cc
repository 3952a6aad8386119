// The rule ids of famc validate (codec/validate/rules.h): one registry, every id in it broken
// by at least one stream of streams/syntax/invalid, every stream breaking only the rule it is
// named for, and no id reported outside the registry; the strict decoder and the lenient one
// name the same rule.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/mesh/mesh_io.h"
#include "codec/syntax/famc_syntax.h"
#include "codec/validate/rules.h"
#include "codec/validate/validator.h"
#include "tests/test_util.h"

namespace famc {
namespace {

struct Checked {
  test::InvalidCase expected;
  std::vector<uint8_t> bytes;
  StaticMesh mesh;
  ValidationReport report;
};

std::vector<Checked> validate_suite() {
  std::vector<Checked> out;
  for (const test::InvalidCase& e : test::invalid_cases()) {
    Checked c;
    c.expected = e;
    c.bytes = test::read_bytes(test::invalid_dir() + e.stream);
    auto mesh = read_static_mesh(test::invalid_dir() + e.mesh);
    EXPECT_TRUE(mesh.ok()) << e.mesh << ": " << mesh.status().message();
    if (!mesh.ok()) continue;
    c.mesh = std::move(*mesh);
    c.report = validate_stream(c.bytes.data(), c.bytes.size(), &c.mesh);
    out.push_back(std::move(c));
  }
  return out;
}

TEST(ValidationRules, TheRegistryListsEachIdOnceWithItsPlace) {
  const auto& rules = validation_rules();
  std::set<std::string> ids;
  size_t table = 0;
  for (const RuleInfo& r : rules) {
    EXPECT_TRUE(ids.insert(r.id).second) << "listed twice: " << r.id;
    EXPECT_FALSE(r.description.empty()) << r.id;
    EXPECT_FALSE(r.place.empty()) << r.id;
    EXPECT_EQ(find_validation_rule(r.id), &r);
    table += r.kind == RuleKind::kTable;
  }
  // The table's checks come from the generated list, each once.
  EXPECT_EQ(table, syntax::kTableCheckCount);
  for (size_t i = 0; i < syntax::kTableCheckCount; ++i) {
    const RuleInfo* r = find_validation_rule(syntax::kTableChecks[i].id);
    ASSERT_NE(r, nullptr) << syntax::kTableChecks[i].id;
    EXPECT_EQ(r->kind, RuleKind::kTable);
    EXPECT_EQ(r->description, syntax::kTableChecks[i].rule);
  }
  EXPECT_EQ(find_validation_rule("decode.rule"), nullptr);  // the old catch-all is gone
  EXPECT_EQ(find_validation_rule("unclassified"), nullptr);
}

TEST(ValidationRules, EveryRuleIsBrokenByAnInvalidStream) {
  const auto suite = validate_suite();
  ASSERT_GE(suite.size(), 40u) << "regenerate with: famc demo -o streams/syntax";
  std::map<std::string, std::string> first_stream;
  for (const Checked& c : suite)
    for (const StreamViolation& v : c.report.violations)
      first_stream.emplace(v.rule, c.expected.stream);
  std::string missing;
  for (const RuleInfo& r : validation_rules()) {
    if (first_stream.count(r.id)) continue;
    if (r.kind == RuleKind::kLimit) continue;  // a cap of the decoder, not a rule
    missing += " " + r.id;
  }
  EXPECT_EQ(missing, "") << "rules no stream of streams/syntax/invalid breaks (add one to "
                            "codec/invalid_streams.cc, then famc demo -o streams/syntax)";
  EXPECT_TRUE(first_stream.count(rule::kDecodeLimit)) << "the huge-cluster-count case";
}

TEST(ValidationRules, EachStreamBreaksOnlyItsRule) {
  for (const Checked& c : validate_suite()) {
    SCOPED_TRACE(c.expected.stream);
    ASSERT_FALSE(c.report.conforms());
    EXPECT_EQ(c.report.violations[0].rule, c.expected.rule) << c.report.violations[0].message;
    EXPECT_EQ(c.report.violations[0].element, c.expected.element);
    EXPECT_EQ(c.report.violations[0].byte_offset, c.expected.offset);
    for (const StreamViolation& v : c.report.violations) {
      EXPECT_NE(find_validation_rule(v.rule), nullptr) << "not in the registry: " << v.rule;
      EXPECT_EQ(v.rule, c.expected.rule) << v.message;
    }
  }
}

TEST(ValidationRules, TheDecoderNamesTheSameRuleStrictAndLenient) {
  for (const Checked& c : validate_suite()) {
    SCOPED_TRACE(c.expected.stream);
    decoder::NullSink sink;
    auto strict = decoder::decode_stream(c.bytes.data(), c.bytes.size(), c.mesh, {}, sink);
    ASSERT_FALSE(strict.ok());
    const StreamViolation v = classify_error(strict.status());
    EXPECT_EQ(v.rule, c.expected.rule) << strict.status().message();
    EXPECT_EQ(v.element, c.expected.element) << strict.status().message();
    EXPECT_EQ(v.byte_offset, c.expected.offset) << strict.status().message();
    decoder::DecodeOptions lenient;
    lenient.lenient = true;
    auto listed = decoder::decode_stream(c.bytes.data(), c.bytes.size(), c.mesh, lenient, sink);
    if (!listed.ok()) continue;  // where decoding is not defined past the violation
    ASSERT_FALSE(listed->violations.empty());
    EXPECT_EQ(listed->violations[0].id, c.expected.rule);
  }
}

TEST(ValidationRules, TheSyntaxReadmeListsEveryRule) {
  const std::string readme = test::read_text(std::string(FAMC_SOURCE_DIR) + "/syntax/README.md");
  for (const RuleInfo& r : validation_rules())
    EXPECT_NE(readme.find("`" + r.id + "`"), std::string::npos) << r.id;
}

TEST(ValidationRules, ATagSurvivesWrapping) {
  const Status st = rule_error(rule::kPartitionClusterId, "run 0: cluster id 3 is too large");
  EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
  EXPECT_EQ(tagged_rule(st.message()), "partition.cluster-id");
  const Status wrapped(st.code(), "partition at byte 81: " + st.message() + " (is it this mesh?)");
  const StreamViolation v = classify_error(wrapped);
  EXPECT_EQ(v.rule, "partition.cluster-id");
  EXPECT_EQ(v.element, "partition");
  EXPECT_EQ(v.byte_offset, 81u);
  EXPECT_EQ(tagged_rule("no tag here"), "");
  // Errors that are not the stream's keep their own kind.
  EXPECT_EQ(classify_error(Status(StatusCode::kIoError, "x: cannot read")).rule.rfind("decode.", 0),
            0u);
  EXPECT_EQ(classify_error(Status(StatusCode::kInvalidArgument, "the mesh has no vertex")).rule,
            "decode.invalid-argument");
}

}  // namespace
}  // namespace famc
