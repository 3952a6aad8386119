#include "codec/validate/rules.h"

#include "codec/syntax/famc_syntax.h"

namespace famc {

namespace {

constexpr char kTagOpen[] = " [rule ";

std::vector<RuleInfo> make_rules() {
  std::vector<RuleInfo> rules;
  auto add = [&](const char* id, RuleKind kind, const char* place, const char* description) {
    rules.push_back({id, description, place, kind});
  };
  // The syntax and CABAC rules first, then the table's checks, then the decoding process.
  bool table_done = false;
  auto add_table = [&] {
    for (size_t i = 0; i < syntax::kTableCheckCount; ++i) {
      const syntax_rt::CheckDesc& c = syntax::kTableChecks[i];
      const std::string id = c.id;
      const std::string structure = id.substr(0, id.find('.'));
      rules.push_back({id, c.rule,
                       "syntax/famc.xml: the <check> of " + structure + " on " + c.element,
                       RuleKind::kTable});
    }
    table_done = true;
  };
  constexpr RuleKind kSyntax = RuleKind::kSyntax, kDecoding = RuleKind::kDecoding,
                     kLimit = RuleKind::kLimit;
#define FAMC_RULE(name, id, kind, place, description) \
  if (!table_done && (kind) != kSyntax) add_table();  \
  add(id, kind, place, description);
#include "codec/validate/rules.def"
#undef FAMC_RULE
  if (!table_done) add_table();
  return rules;
}

}  // namespace

const std::vector<RuleInfo>& validation_rules() {
  static const std::vector<RuleInfo> rules = make_rules();
  return rules;
}

const RuleInfo* find_validation_rule(std::string_view id) {
  for (const RuleInfo& r : validation_rules())
    if (r.id == id) return &r;
  return nullptr;
}

std::string rule_tag(const char* id) {
  return std::string(kTagOpen) + id + "]";
}

Status rule_error(const char* id, const std::string& message) {
  return Status(StatusCode::kInvalidStream, message + rule_tag(id));
}

std::string tagged_rule(const std::string& message) {
  const size_t at = message.rfind(kTagOpen);
  if (at == std::string::npos) return "";
  const size_t from = at + sizeof kTagOpen - 1;
  const size_t end = message.find(']', from);
  if (end == std::string::npos) return "";
  return message.substr(from, end - from);
}

}  // namespace famc
