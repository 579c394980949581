#include "bonestream/transport/dash_mpd_reader.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>

namespace bonestream::transport {
namespace {

using Attributes = std::map<std::string, std::string>;

// The opening tag of the first element `name` at or after `from` (`<name` followed by a space,
// '/' or '>'): its attributes, and *end = the offset after the tag; npos when there is none.
size_t FindElement(const std::string& xml, const std::string& name, size_t from, size_t limit, Attributes* attrs, size_t* end) {
  for (size_t p = xml.find("<" + name, from); p != std::string::npos && p < limit; p = xml.find("<" + name, p + 1)) {
    const size_t q = p + 1 + name.size();
    if (q >= xml.size() || !(std::isspace(static_cast<unsigned char>(xml[q])) || xml[q] == '/' || xml[q] == '>')) continue;
    const size_t close = xml.find('>', q);
    if (close == std::string::npos) return std::string::npos;
    attrs->clear();
    size_t i = q;
    while (i < close) {
      while (i < close && (std::isspace(static_cast<unsigned char>(xml[i])) || xml[i] == '/')) ++i;
      const size_t eq = xml.find('=', i);
      if (eq == std::string::npos || eq >= close) break;
      std::string key = xml.substr(i, eq - i);
      while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
      size_t v = eq + 1;
      while (v < close && std::isspace(static_cast<unsigned char>(xml[v]))) ++v;
      if (v >= close || (xml[v] != '"' && xml[v] != '\'')) break;
      const size_t ve = xml.find(xml[v], v + 1);
      if (ve == std::string::npos || ve > close) break;
      (*attrs)[key] = xml.substr(v + 1, ve - v - 1);
      i = ve + 1;
    }
    *end = close + 1;
    return p;
  }
  return std::string::npos;
}

Result<uint64_t> ParseU64(const Attributes& a, const std::string& key, const std::string& where, uint64_t fallback, bool required) {
  auto it = a.find(key);
  if (it == a.end()) {
    if (required) return MakeError(ErrorCode::kParse, "MPD: " + where + " has no " + key);
    return fallback;
  }
  char* e = nullptr;
  const unsigned long long v = std::strtoull(it->second.c_str(), &e, 10);
  if (it->second.empty() || *e != '\0') return MakeError(ErrorCode::kParse, "MPD: " + where + "@" + key + " = \"" + it->second + "\" is not a number");
  return static_cast<uint64_t>(v);
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

}  // namespace

Result<double> ParseIsoDuration(const std::string& s) {
  if (s.size() < 3 || s[0] != 'P') return MakeError(ErrorCode::kParse, "\"" + s + "\" is not an ISO 8601 duration (PT…S)");
  double total = 0;
  bool in_time = false;
  size_t i = 1;
  while (i < s.size()) {
    if (s[i] == 'T') {
      in_time = true;
      ++i;
      continue;
    }
    char* e = nullptr;
    const double v = std::strtod(s.c_str() + i, &e);
    const size_t used = static_cast<size_t>(e - (s.c_str() + i));
    if (used == 0 || i + used >= s.size()) return MakeError(ErrorCode::kParse, "\"" + s + "\" is not an ISO 8601 duration (PT…S)");
    const char unit = s[i + used];
    if (!in_time && unit == 'D') total += v * 86400;
    else if (in_time && unit == 'H') total += v * 3600;
    else if (in_time && unit == 'M') total += v * 60;
    else if (in_time && unit == 'S') total += v;
    else return MakeError(ErrorCode::kParse, "\"" + s + "\": unit '" + std::string(1, unit) + "' not supported in an MPD duration");
    i += used + 1;
  }
  return total;
}

Result<uint64_t> ParseIsoDateTime(const std::string& s) {
  int y, mo, d, h, mi;
  double sec;
  int n = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &sec, &n) != 6 || mo < 1 || mo > 12 || d < 1 || d > 31 ||
      h > 23 || mi > 59 || sec < 0 || sec >= 61)
    return MakeError(ErrorCode::kParse, "\"" + s + "\" is not an ISO 8601 date-time (YYYY-MM-DDTHH:MM:SS[.fff]Z)");
  const std::string zone = s.substr(static_cast<size_t>(n));
  if (zone != "Z" && zone != "+00:00" && !zone.empty())
    return MakeError(ErrorCode::kParse, "\"" + s + "\": only UTC times (Z) are read");
  // days from the civil date (proleptic Gregorian), H. Hinnant's algorithm
  const int yy = y - (mo <= 2);
  const int era = (yy >= 0 ? yy : yy - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(yy - era * 400);
  const unsigned doy = static_cast<unsigned>((153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1);
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const long long days = static_cast<long long>(era) * 146097 + static_cast<long long>(doe) - 719468;
  if (days < 0) return MakeError(ErrorCode::kParse, "\"" + s + "\": before 1970");
  return static_cast<uint64_t>(days) * 86400000000ull + static_cast<uint64_t>(h) * 3600000000ull + static_cast<uint64_t>(mi) * 60000000ull +
         static_cast<uint64_t>(sec * 1e6 + 0.5);
}

std::string FormatIsoDateTime(uint64_t unix_us) {
  const std::time_t t = static_cast<std::time_t>(unix_us / 1000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03uZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min,
                tm.tm_sec, static_cast<unsigned>((unix_us / 1000) % 1000));
  return buf;
}

std::string DashMpdView::MediaName(uint64_t number) const {
  std::string s = media;
  s = Replace(s, "$Number$", std::to_string(number));
  const size_t p = s.find("$Number%0");
  if (p != std::string::npos) {
    const size_t e = s.find("d$", p);
    if (e != std::string::npos) {
      const int width = std::atoi(s.c_str() + p + 9);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%0*llu", width, static_cast<unsigned long long>(number));
      s.replace(p, e + 2 - p, buf);
    }
  }
  return s;
}

Result<DashMpdView> ParseDashMpd(const std::string& xml) {
  DashMpdView v;
  Attributes a;
  size_t end = 0;
  if (FindElement(xml, "MPD", 0, xml.size(), &a, &end) == std::string::npos) return MakeError(ErrorCode::kParse, "MPD: no <MPD> element");
  const std::string type = a.count("type") ? a["type"] : "static";
  if (type != "static" && type != "dynamic") return MakeError(ErrorCode::kParse, "MPD@type = \"" + type + "\" (static or dynamic)");
  v.dynamic = type == "dynamic";
  if (v.dynamic) {
    if (!a.count("availabilityStartTime")) return MakeError(ErrorCode::kParse, "MPD: a dynamic MPD without availabilityStartTime");
    BS_ASSIGN_OR_RETURN(v.availability_start_us, ParseIsoDateTime(a["availabilityStartTime"]));
  }
  if (a.count("minimumUpdatePeriod")) {
    v.has_minimum_update_period = true;
    BS_ASSIGN_OR_RETURN(v.minimum_update_period_s, ParseIsoDuration(a["minimumUpdatePeriod"]));
  }
  if (a.count("timeShiftBufferDepth")) {
    BS_ASSIGN_OR_RETURN(v.time_shift_buffer_s, ParseIsoDuration(a["timeShiftBufferDepth"]));
  }
  if (a.count("mediaPresentationDuration")) {
    BS_ASSIGN_OR_RETURN(v.media_presentation_duration_s, ParseIsoDuration(a["mediaPresentationDuration"]));
  }
  size_t rep_end = 0;
  const size_t rep = FindElement(xml, "Representation", end, xml.size(), &a, &rep_end);
  if (rep == std::string::npos) return MakeError(ErrorCode::kParse, "MPD: no <Representation>");
  v.representation_id = a.count("id") ? a["id"] : "";
  // the SegmentTemplate: in the Representation, or (before it) in the AdaptationSet
  size_t st_end = 0;
  size_t st = FindElement(xml, "SegmentTemplate", rep_end, xml.size(), &a, &st_end);
  if (st == std::string::npos) st = FindElement(xml, "SegmentTemplate", end, rep, &a, &st_end);
  if (st == std::string::npos) return MakeError(ErrorCode::kParse, "MPD: no <SegmentTemplate> (only template addressing is read)");
  BS_ASSIGN_OR_RETURN(const uint64_t ts, ParseU64(a, "timescale", "SegmentTemplate", 1, false));
  if (ts == 0 || ts > 0xFFFFFFFFull) return MakeError(ErrorCode::kParse, "MPD: SegmentTemplate@timescale out of range");
  v.timescale = static_cast<uint32_t>(ts);
  BS_ASSIGN_OR_RETURN(v.start_number, ParseU64(a, "startNumber", "SegmentTemplate", 1, false));
  if (!a.count("media") || a["media"].find("$Number") == std::string::npos)
    return MakeError(ErrorCode::kParse, "MPD: SegmentTemplate@media has no $Number$");
  v.media = Replace(a["media"], "$RepresentationID$", v.representation_id);
  if (!a.count("initialization")) return MakeError(ErrorCode::kParse, "MPD: SegmentTemplate has no initialization");
  v.initialization = Replace(a["initialization"], "$RepresentationID$", v.representation_id);
  const size_t tl_close = xml.find("</SegmentTimeline>", st_end);
  if (tl_close == std::string::npos) return MakeError(ErrorCode::kParse, "MPD: SegmentTemplate without a SegmentTimeline");
  uint64_t t = 0, number = v.start_number;
  size_t s_end = st_end;
  for (size_t s = FindElement(xml, "S", s_end, tl_close, &a, &s_end); s != std::string::npos; s = FindElement(xml, "S", s_end, tl_close, &a, &s_end)) {
    BS_ASSIGN_OR_RETURN(t, ParseU64(a, "t", "S", t, false));
    BS_ASSIGN_OR_RETURN(const uint64_t d, ParseU64(a, "d", "S", 0, true));
    if (d == 0) return MakeError(ErrorCode::kParse, "MPD: S@d = 0");
    BS_ASSIGN_OR_RETURN(const uint64_t r, ParseU64(a, "r", "S", 0, false));
    if (r > 1000000) return MakeError(ErrorCode::kParse, "MPD: S@r too large");
    for (uint64_t k = 0; k <= r; ++k) {
      v.segments.push_back({number++, t, d});
      t += d;
    }
  }
  return v;
}

}  // namespace bonestream::transport
