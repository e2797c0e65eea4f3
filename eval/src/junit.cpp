// JUnit XML writer (junit.hpp).
#include "heed/eval/junit.hpp"

#include <unistd.h>

#include <cstdio>
#include <ctime>

#include <nlohmann/json.hpp>

#include "files.hpp"

namespace heed::eval {

std::string xml_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      case '\t': o += "&#9;"; break;
      case '\n': o += "&#10;"; break;
      case '\r': o += "&#13;"; break;
      default:
        if (c < 0x20 || c == 0x7F) o += "\xEF\xBF\xBD";  // not allowed in XML 1.0
        else o += ch;
    }
  }
  return o;
}

namespace {
std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s < 0 ? 0.0 : s);
  return b;
}
// Character data: newlines kept as they are (only attributes need them as references).
std::string text(const std::string& s) {
  std::string o;
  for (const char ch : s) {
    if (ch == '\n' || ch == '\t') o += ch;
    else o += xml_escape(std::string(1, ch));
  }
  return o;
}
}  // namespace

std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, double time_s) {
  std::size_t failures = 0, errors = 0;
  for (const auto& c : cases)
    if (c.failure) (c.error ? errors : failures) += 1;
  char host[256] = "localhost";
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "localhost");
  host[sizeof host - 1] = '\0';
  char stamp[32] = "1970-01-01T00:00:00";
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  if (::gmtime_r(&now, &tm) != nullptr) std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
  std::string o = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<testsuites>\n";
  o += "  <testsuite name=\"" + xml_escape(suite) + "\" tests=\"" + std::to_string(cases.size()) + "\" failures=\"" +
       std::to_string(failures) + "\" errors=\"" + std::to_string(errors) + "\" skipped=\"0\" time=\"" +
       seconds(time_s) + "\" timestamp=\"" + stamp + "\" hostname=\"" + xml_escape(host) + "\">\n";
  for (const auto& c : cases) {
    o += "    <testcase classname=\"" + xml_escape(c.classname) + "\" name=\"" + xml_escape(c.name) + "\" time=\"" +
         seconds(c.time_s) + "\">\n";
    if (c.failure) {
      const char* element = c.error ? "error" : "failure";
      o += std::string("      <") + element + " message=\"" + xml_escape(*c.failure) + "\" type=\"" +
           xml_escape(c.failure_type.empty() ? element : c.failure_type) + "\">" + text(*c.failure) + "</" + element +
           ">\n";
    }
    if (!c.system_out.empty()) o += "      <system-out>" + text(c.system_out) + "</system-out>\n";
    o += "    </testcase>\n";
  }
  o += "  </testsuite>\n</testsuites>\n";
  return o;
}

Status write_junit(const std::filesystem::path& file, const std::string& suite, const std::vector<JUnitCase>& cases,
                   double time_s) {
  return write_text(file, junit_xml(suite, cases, time_s));
}

Status write_run_junit(const std::filesystem::path& file, const std::string& result_json,
                       const std::string& replay_command, const std::string& mcap, double wall_s) {
  const auto r = nlohmann::json::parse(result_json, nullptr, false);
  if (!r.is_object() || !r.contains("success")) return Error{"the run left no result to report"};
  const std::string scenario = r.value("scenario", std::string("scenario"));
  JUnitCase c;
  c.classname = "run." + std::filesystem::path(scenario).stem().string();
  c.name = std::filesystem::path(scenario).stem().string() + " seed " +
           (r.contains("seed") && r["seed"].is_number() ? std::to_string(r["seed"].get<long>()) : std::string("-"));
  c.time_s = wall_s;
  if (!r.value("success", false)) {
    c.failure = r.contains("failure") && r["failure"].is_string() ? r["failure"].get<std::string>() : "failed";
    c.failure_type = "failure";
  }
  c.system_out = "replay: " + replay_command + "\n";
  if (!mcap.empty()) c.system_out += "mcap: " + std::filesystem::absolute(mcap).string() + "\n";
  return write_junit(file, "heed run", {c}, wall_s);
}

}  // namespace heed::eval
