// Every rule id `famc validate` reports: the generic syntax rules, the table's own <check>s
// (from the generated syntax::kTableChecks) and one id per check of the decoding process. An
// error of the decoding process carries its id at the end of its message, " [rule ID]" (the
// form the table's checks use), so that it survives being wrapped with a location; a
// lenient-mode violation carries it in Violation::id.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "codec/status.h"

namespace famc {

enum class RuleKind {
  kSyntax,    // checked by the generated reader or on every CABAC stream
  kTable,     // a <check> of syntax/famc.xml
  kDecoding,  // a check of the decoding process (needs the static mesh)
  kLimit,     // a cap of DecodeLimits: not a rule of the stream, no stream need break it
};

struct RuleInfo {
  std::string id;           // "partition.cluster-id", "LDFrame.1", ...
  std::string description;  // what a stream that breaks it does
  std::string place;        // the element of syntax/famc.xml, or the section of the spec
  RuleKind kind = RuleKind::kDecoding;
};

// In the order of rules.def, the table's checks after the syntax and CABAC rules.
const std::vector<RuleInfo>& validation_rules();
const RuleInfo* find_validation_rule(std::string_view id);

// The ids of rules.def as constants, for the error sites: rule::kPartitionClusterId.
namespace rule {
#define FAMC_RULE(name, id, kind, place, description) inline constexpr char name[] = id;
#include "codec/validate/rules.def"
#undef FAMC_RULE
}  // namespace rule

// " [rule ID]", appended to the message of an error that breaks rule ID.
std::string rule_tag(const char* id);
// A kInvalidStream error breaking rule `id`: the message, then its tag.
Status rule_error(const char* id, const std::string& message);
// The id a message is tagged with, or "" (the last tag, should a wrapper have added one).
std::string tagged_rule(const std::string& message);

}  // namespace famc
