#include "conformance/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <pugixml.hpp>

#include "codec/io/file_io.h"
#include "codec/io/json_text.h"

namespace famc::conformance {

StatusOr<ReportFormat> report_format(const std::string& name) {
  if (name == "md" || name == "markdown") return ReportFormat::kMarkdown;
  if (name == "json") return ReportFormat::kJson;
  if (name == "junit") return ReportFormat::kJunit;
  return Status(StatusCode::kInvalidArgument,
                "report format '" + name + "' is not md, json or junit");
}

namespace {

std::string seconds(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string exactness(const CaseResult& r) {
  if (r.stats.values == 0) return "";
  return std::to_string(r.stats.exact) + "/" + std::to_string(r.stats.values);
}

std::string markdown(const Suite& suite, const std::vector<CaseResult>& results, const Summary& s,
                     const std::string& decoder) {
  std::ostringstream o;
  o << "# Conformance: " << (suite.name.empty() ? suite.path : suite.name) << "\n\n";
  o << "Decoder: " << decoder << "  \n";
  o << s.total << " cases: " << s.success << " SUCCESS, " << s.fail << " FAIL, " << s.error
    << " ERROR, " << s.not_supported << " NOT_SUPPORTED, " << s.timeout << " TIMEOUT, in "
    << seconds(s.seconds) << " s";
  if (s.values) o << "; " << s.exact << " of " << s.values << " decoded values bit-exact";
  o << "\n\n| case | type | verdict | checks | bit-exact | s | first divergence |\n";
  o << "|---|---|---|---|---|---|---|\n";
  for (const CaseResult& r : results) {
    std::string checks;
    for (const std::string& c : r.checks) checks += (checks.empty() ? "" : ", ") + c;
    o << "| " << md_cell(r.name) << " | " << case_type_name(r.type) << " | "
      << verdict_name(r.verdict) << " | " << checks << " | " << exactness(r) << " | "
      << seconds(r.seconds) << " | " << md_cell(r.message) << " |\n";
  }
  return o.str();
}

std::string json(const Suite& suite, const std::vector<CaseResult>& results, const Summary& s,
                 const std::string& decoder) {
  std::ostringstream o;
  o << "{\n  \"suite\": " << json_string(suite.name)
    << ",\n  \"manifest\": " << json_string(suite.path)
    << ",\n  \"decoder\": " << json_string(decoder) << ",\n  \"summary\": {\"total\": " << s.total
    << ", \"SUCCESS\": " << s.success << ", \"FAIL\": " << s.fail << ", \"ERROR\": " << s.error
    << ", \"NOT_SUPPORTED\": " << s.not_supported << ", \"TIMEOUT\": " << s.timeout
    << ", \"values\": " << s.values << ", \"bit_exact\": " << s.exact
    << ", \"seconds\": " << seconds(s.seconds) << "},\n  \"cases\": [";
  for (size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    o << (i ? ",\n" : "\n") << "    {\"name\": " << json_string(r.name)
      << ", \"type\": " << json_string(case_type_name(r.type))
      << ", \"verdict\": " << json_string(verdict_name(r.verdict))
      << ", \"seconds\": " << seconds(r.seconds) << ", \"message\": " << json_string(r.message)
      << ", \"checks\": [";
    for (size_t k = 0; k < r.checks.size(); ++k) o << (k ? ", " : "") << json_string(r.checks[k]);
    o << "], \"values\": " << r.stats.values << ", \"bit_exact\": " << r.stats.exact
      << ", \"max_coord_error\": " << json_number(r.stats.max_coord_error)
      << ", \"max_normal_error\": " << json_number(r.stats.max_normal_error)
      << ", \"divergences\": [";
    for (size_t k = 0; k < r.divergences.size(); ++k) {
      const Divergence& d = r.divergences[k];
      o << (k ? ", " : "") << "{\"check\": " << json_string(d.check)
        << ", \"text\": " << json_string(d.text);
      if (d.line) {
        o << ", \"line\": " << d.line << ", \"offset\": " << json_string(d.offset)
          << ", \"element\": " << json_string(d.element)
          << ", \"expected\": " << json_string(d.expected)
          << ", \"actual\": " << json_string(d.actual);
      }
      if (d.frame >= 0) {
        o << ", \"frame\": " << d.frame << ", \"index\": " << d.index << ", \"expected\": ["
          << json_number(d.expected_xyz[0]) << ", " << json_number(d.expected_xyz[1]) << ", "
          << json_number(d.expected_xyz[2]) << "], \"actual\": [" << json_number(d.actual_xyz[0])
          << ", " << json_number(d.actual_xyz[1]) << ", " << json_number(d.actual_xyz[2])
          << "], \"error\": " << json_number(d.error)
          << ", \"tolerance\": " << json_number(d.tolerance);
      }
      if (d.byte >= 0) o << ", \"byte\": " << d.byte;
      o << "}";
    }
    o << "]";
    if (!r.decoder_log.empty()) o << ", \"decoder_log\": " << json_string(r.decoder_log);
    o << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

std::string junit(const Suite& suite, const std::vector<CaseResult>& results, const Summary& s,
                  const std::string& decoder) {
  pugi::xml_document doc;
  pugi::xml_node all = doc.append_child("testsuites");
  const std::string name = "famc-conformance." + (suite.name.empty() ? "suite" : suite.name);
  all.append_attribute("name") = name.c_str();
  all.append_attribute("tests") = static_cast<unsigned long long>(s.total);
  all.append_attribute("failures") = static_cast<unsigned long long>(s.fail);
  all.append_attribute("errors") = static_cast<unsigned long long>(s.error + s.timeout);
  all.append_attribute("skipped") = static_cast<unsigned long long>(s.not_supported);
  all.append_attribute("time") = seconds(s.seconds).c_str();
  pugi::xml_node ts = all.append_child("testsuite");
  ts.append_attribute("name") = name.c_str();
  ts.append_attribute("tests") = static_cast<unsigned long long>(s.total);
  ts.append_attribute("failures") = static_cast<unsigned long long>(s.fail);
  ts.append_attribute("errors") = static_cast<unsigned long long>(s.error + s.timeout);
  ts.append_attribute("skipped") = static_cast<unsigned long long>(s.not_supported);
  ts.append_attribute("time") = seconds(s.seconds).c_str();
  pugi::xml_node props = ts.append_child("properties");
  pugi::xml_node p = props.append_child("property");
  p.append_attribute("name") = "decoder";
  p.append_attribute("value") = decoder.c_str();
  p = props.append_child("property");
  p.append_attribute("name") = "manifest";
  p.append_attribute("value") = suite.path.c_str();
  for (const CaseResult& r : results) {
    pugi::xml_node tc = ts.append_child("testcase");
    tc.append_attribute("classname") = name.c_str();
    tc.append_attribute("name") = r.name.c_str();
    tc.append_attribute("time") = seconds(r.seconds).c_str();
    std::string body;
    for (const Divergence& d : r.divergences) body += d.text + "\n";
    if (!r.decoder_log.empty()) body += "decoder stderr:\n" + r.decoder_log + "\n";
    switch (r.verdict) {
      case Verdict::kSuccess: break;
      case Verdict::kFail: {
        pugi::xml_node f = tc.append_child("failure");
        f.append_attribute("type") = "FAIL";
        f.append_attribute("message") = r.message.c_str();
        f.text() = body.c_str();
        break;
      }
      case Verdict::kError:
      case Verdict::kTimeout: {
        pugi::xml_node f = tc.append_child("error");
        f.append_attribute("type") = verdict_name(r.verdict);
        f.append_attribute("message") = r.message.c_str();
        if (!body.empty()) f.text() = body.c_str();
        break;
      }
      case Verdict::kNotSupported: {
        pugi::xml_node f = tc.append_child("skipped");
        f.append_attribute("message") = ("NOT_SUPPORTED: " + r.message).c_str();
        break;
      }
    }
    if (r.stats.values) {
      const std::string out = "verdict " + std::string(verdict_name(r.verdict)) + "; " +
                              exactness(r) + " decoded values bit-exact\n";
      tc.append_child("system-out").text() = out.c_str();
    }
  }
  std::ostringstream os;
  doc.save(os, "  ", pugi::format_default | pugi::format_no_declaration, pugi::encoding_utf8);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + os.str();
}

}  // namespace

std::string render_report(ReportFormat format, const Suite& suite,
                          const std::vector<CaseResult>& results, const Summary& summary,
                          const std::string& decoder) {
  switch (format) {
    case ReportFormat::kMarkdown: return markdown(suite, results, summary, decoder);
    case ReportFormat::kJson: return json(suite, results, summary, decoder);
    case ReportFormat::kJunit: return junit(suite, results, summary, decoder);
  }
  return "";
}

Status write_report(ReportFormat format, const std::string& path, const Suite& suite,
                    const std::vector<CaseResult>& results, const Summary& summary,
                    const std::string& decoder) {
  return write_file_atomic(path, render_report(format, suite, results, summary, decoder));
}

}  // namespace famc::conformance
