// Sections JSON v1 read/write (docs/sections-json.md). nlohmann-json only, no CGAL.
//
// Reading: every value is checked with its JSON path ("sections[3].regions[1].outer[7]"),
// so an error names the file, the section id (when known), the path and the problem.
// Writing: numbers go through nlohmann's shortest round-trip formatting (Grisu2 with
// 17-digit fallback), so write -> read reproduces every double bit for bit, including
// -0.0 and subnormals. Non-finite values cannot be written (JSON has no such numbers).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "xsect/common/errors.h"
#include "xsect/sections/io.h"

namespace xsect::sections {
namespace {

using nlohmann::json;

/// Where we are in the document: file, section id (once read) and the JSON path.
struct Ctx {
  const std::string& file;
  std::optional<std::string> section;

  [[noreturn]] void fail(const std::string& path, const std::string& problem,
                         const std::string& hint = {}) const {
    throw InputError(file, section, path, problem, hint);
  }
};

std::string idx(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}
std::string key(const std::string& path, const char* k) {
  return path.empty() ? std::string(k) : path + "." + k;
}

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::binary: return "binary";
    case json::value_t::discarded: return "discarded";
    default: return "a number";
  }
}

const json& member(const Ctx& c, const json& obj, const std::string& path, const char* k) {
  auto it = obj.find(k);
  if (it == obj.end()) c.fail(key(path, k), "missing required field");
  return *it;
}

void expect_object(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_object()) c.fail(path, std::string("expected an object, got ") + type_name(j));
}
void expect_array(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_array()) c.fail(path, std::string("expected an array, got ") + type_name(j));
}

double get_number(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_number())
    c.fail(path, std::string("expected a number, got ") + type_name(j));
  const double d = j.get<double>();
  // nlohmann turns an overflowing literal such as 1e999 into infinity; refuse it.
  if (!std::isfinite(d)) c.fail(path, "number is not finite (overflow such as 1e999?)");
  return d;
}

template <std::size_t N>
std::array<double, N> get_fixed(const Ctx& c, const json& j, const std::string& path) {
  expect_array(c, j, path);
  if (j.size() != N)
    c.fail(path, "expected " + std::to_string(N) + " numbers, got " + std::to_string(j.size()));
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = get_number(c, j[i], idx(path, i));
  return a;
}

Point3 get_point3(const Ctx& c, const json& j, const std::string& path) {
  const auto a = get_fixed<3>(c, j, path);
  return {a[0], a[1], a[2]};
}

Ring2 get_ring(const Ctx& c, const json& j, const std::string& path) {
  expect_array(c, j, path);
  Ring2 r;
  r.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto a = get_fixed<2>(c, j[i], idx(path, i));
    r.push_back({a[0], a[1]});
  }
  return r;
}

Polygon2WithHoles get_polygon(const Ctx& c, const json& j, const std::string& path) {
  expect_object(c, j, path);
  Polygon2WithHoles p;
  p.outer = get_ring(c, member(c, j, path, "outer"), key(path, "outer"));
  auto it = j.find("holes");
  if (it != j.end()) {
    const std::string hp = key(path, "holes");
    expect_array(c, *it, hp);
    for (std::size_t i = 0; i < it->size(); ++i) p.holes.push_back(get_ring(c, (*it)[i], idx(hp, i)));
  }
  return p;
}

Label get_label_id(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_number_integer()) {
    if (j.is_number_float()) {
      const double d = j.get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 2147483648.0)
        return static_cast<Label>(d);  // "1.0" is an integer written as a float
    }
    c.fail(path, std::string("expected an integer label id, got ") + type_name(j));
  }
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<Label>::max()))
      c.fail(path, "label id " + std::to_string(u) + " out of range (32-bit signed)");
    return static_cast<Label>(u);
  }
  const auto v = j.get<std::int64_t>();
  if (v < std::numeric_limits<Label>::min() || v > std::numeric_limits<Label>::max())
    c.fail(path, "label id " + std::to_string(v) + " out of range (32-bit signed)");
  return static_cast<Label>(v);
}

std::string get_string(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_string()) c.fail(path, std::string("expected a string, got ") + type_name(j));
  return j.get<std::string>();
}

// ---- writing --------------------------------------------------------------------------

void put_number(std::string& out, double d, const std::string& what) {
  if (!std::isfinite(d))
    throw InputError("", std::nullopt, what, "cannot write a non-finite number to JSON");
  out += json(d).dump();
}

void put_point2(std::string& out, const Point2& p, const std::string& what) {
  out += '[';
  put_number(out, p.x, what);
  out += ',';
  put_number(out, p.y, what);
  out += ']';
}

void put_point3(std::string& out, const Point3& p, const std::string& what) {
  out += '[';
  put_number(out, p.x, what);
  out += ", ";
  put_number(out, p.y, what);
  out += ", ";
  put_number(out, p.z, what);
  out += ']';
}

void put_ring(std::string& out, const Ring2& r, const std::string& what) {
  out += '[';
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (i) out += (i % 8 == 0) ? ",\n          " : ", ";
    put_point2(out, r[i], what);
  }
  out += ']';
}

void put_polygon(std::string& out, const Polygon2WithHoles& p, const std::string& what) {
  out += "\"outer\": ";
  put_ring(out, p.outer, what + ".outer");
  if (!p.holes.empty()) {
    out += ",\n         \"holes\": [";
    for (std::size_t i = 0; i < p.holes.size(); ++i) {
      if (i) out += ",\n                   ";
      put_ring(out, p.holes[i], what + ".holes");
    }
    out += ']';
  }
}

/// SAX handler that builds the DOM (nlohmann's own builder) and tracks the JSON path, so
/// a syntax error or an overflowing number ("1e999") is reported with its path.
class PathSax {
 public:
  PathSax(json& root, const std::string& file, const std::string& text)
      : dom_(root, true), file_(file), text_(text) {}

  bool null() { return value(), dom_.null(); }
  bool boolean(bool b) { return value(), dom_.boolean(b); }
  bool number_integer(json::number_integer_t v) { return value(), dom_.number_integer(v); }
  bool number_unsigned(json::number_unsigned_t v) { return value(), dom_.number_unsigned(v); }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return value(), dom_.number_float(v, s);
  }
  bool string(json::string_t& s) { return value(), dom_.string(s); }
  bool binary(json::binary_t& b) { return value(), dom_.binary(b); }
  bool start_object(std::size_t n) {
    value();
    frames_.push_back({false, 0, 0, {}});
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    frames_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    value();
    frames_.push_back({true, 0, 0, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return dom_.end_array();
  }
  [[noreturn]] bool parse_error(std::size_t pos, const std::string& token,
                                const nlohmann::detail::exception& e) {
    std::string msg = e.what();  // "[json.exception.parse_error.101] parse error at ..."
    const auto close = msg.find("] ");
    if (close != std::string::npos) msg = msg.substr(close + 2);
    (void)token;
    if (msg.find(" at line ") == std::string::npos) msg += " at " + line_col(pos);
    throw InputError(file_, std::nullopt, path(), "not valid JSON (" + msg + ")",
                     "JSON numbers must be finite; NaN and Infinity are not JSON");
  }

 private:
  struct Frame {
    bool is_array;
    std::size_t next, cur;  // arrays: index of the next element, of the current one
    std::string key;        // objects: the current key
  };
  void value() {
    if (!frames_.empty() && frames_.back().is_array) frames_.back().cur = frames_.back().next++;
  }
  /// Path of the value being parsed (the pending element for the innermost array).
  std::string path() const {
    std::string p;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      const bool top = i + 1 == frames_.size();
      if (f.is_array)
        p += "[" + std::to_string(top ? f.next : f.cur) + "]";
      else if (!f.key.empty())
        p += (p.empty() ? "" : ".") + f.key;
    }
    return p;
  }

  /// 1-based line and column of byte offset `pos` (nlohmann counts one past the token).
  std::string line_col(std::size_t pos) const {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < pos && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(col);
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  const std::string& file_;
  const std::string& text_;
  std::vector<Frame> frames_;
};

}  // namespace

SectionSet parse_sections_json(const std::string& text, const std::string& source_name,
                               ReadNotes* notes) {
  json doc;
  PathSax sax(doc, source_name, text);
  json::sax_parse(text, &sax);
  Ctx c{source_name, std::nullopt};
  expect_object(c, doc, "(document)");
  {
    const json& f = member(c, doc, "", "format");
    if (!f.is_string() || f.get<std::string>() != "xsect-sections")
      c.fail("format", "expected \"xsect-sections\", got " + f.dump(),
             "this is not an xsect sections file");
    const json& v = member(c, doc, "", "version");
    if (!v.is_number_integer() || v.get<std::int64_t>() != 1)
      c.fail("version", "unsupported version " + v.dump() + " (this build reads version 1)");
  }
  SectionSet s;
  if (auto it = doc.find("units"); it != doc.end()) {
    s.units = get_string(c, *it, "units");
    if (s.units != "mm") c.fail("units", "unsupported units \"" + s.units + "\" (only \"mm\")");
  }
  if (auto it = doc.find("labels"); it != doc.end()) {
    expect_array(c, *it, "labels");
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string p = idx("labels", i);
      const json& l = (*it)[i];
      expect_object(c, l, p);
      LabelInfo li;
      li.id = get_label_id(c, member(c, l, p, "id"), key(p, "id"));
      if (auto n = l.find("name"); n != l.end()) li.name = get_string(c, *n, key(p, "name"));
      if (auto col = l.find("color"); col != l.end()) li.color = get_fixed<3>(c, *col, key(p, "color"));
      s.labels.push_back(std::move(li));
    }
  }
  if (auto it = doc.find("box"); it != doc.end() && !it->is_null()) {
    expect_object(c, *it, "box");
    Box3 b;
    b.min = get_point3(c, member(c, *it, "box", "min"), "box.min");
    b.max = get_point3(c, member(c, *it, "box", "max"), "box.max");
    s.box = b;
  }
  const json& secs = member(c, doc, "", "sections");
  expect_array(c, secs, "sections");
  s.sections.reserve(secs.size());
  for (std::size_t i = 0; i < secs.size(); ++i) {
    const std::string p = idx("sections", i);
    const json& js = secs[i];
    c.section.reset();
    expect_object(c, js, p);
    Section sec;
    sec.id = get_string(c, member(c, js, p, "id"), key(p, "id"));
    c.section = sec.id;
    sec.origin = get_point3(c, member(c, js, p, "origin"), key(p, "origin"));
    sec.u = get_point3(c, member(c, js, p, "u"), key(p, "u"));
    sec.v = get_point3(c, member(c, js, p, "v"), key(p, "v"));
    if (auto k = js.find("known"); k != js.end() && !k->is_null()) {
      const std::string kp = key(p, "known");
      expect_array(c, *k, kp);
      std::vector<Polygon2WithHoles> known;
      for (std::size_t j = 0; j < k->size(); ++j) known.push_back(get_polygon(c, (*k)[j], idx(kp, j)));
      sec.known = std::move(known);
    }
    const std::string rp = key(p, "regions");
    const json& regs = member(c, js, p, "regions");
    expect_array(c, regs, rp);
    for (std::size_t j = 0; j < regs.size(); ++j) {
      const std::string q = idx(rp, j);
      expect_object(c, regs[j], q);
      Region r;
      r.label = get_label_id(c, member(c, regs[j], q, "label"), key(q, "label"));
      r.shape = get_polygon(c, regs[j], q);
      sec.regions.push_back(std::move(r));
    }
    s.sections.push_back(std::move(sec));
  }
  (void)notes;  // the JSON reader has nothing to report; validation reports repairs
  return s;
}

SectionSet read_sections_json(const std::string& path, ReadNotes* notes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::nullopt, "", "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, std::nullopt, "", "read error");
  return parse_sections_json(ss.str(), path, notes);
}

std::string sections_to_json(const SectionSet& s) {
  std::string out;
  out.reserve(64 + 40 * count_vertices(s));
  out += "{\"format\": \"xsect-sections\", \"version\": 1, \"units\": ";
  out += json(s.units).dump();
  out += ",\n \"labels\": [";
  for (std::size_t i = 0; i < s.labels.size(); ++i) {
    const auto& l = s.labels[i];
    out += i ? ",\n   " : "\n   ";
    out += "{\"id\": " + std::to_string(l.id) + ", \"name\": " + json(l.name).dump() +
           ", \"color\": [";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ", ";
      put_number(out, l.color[k], "labels.color");
    }
    out += "]}";
  }
  out += "]";
  if (s.box) {
    out += ",\n \"box\": {\"min\": ";
    put_point3(out, s.box->min, "box.min");
    out += ", \"max\": ";
    put_point3(out, s.box->max, "box.max");
    out += "}";
  }
  out += ",\n \"sections\": [";
  for (std::size_t i = 0; i < s.sections.size(); ++i) {
    const Section& sec = s.sections[i];
    const std::string p = idx("sections", i);
    out += i ? ",\n  {" : "\n  {";
    out += "\"id\": " + json(sec.id).dump() + ",\n   \"origin\": ";
    put_point3(out, sec.origin, p + ".origin");
    out += ", \"u\": ";
    put_point3(out, sec.u, p + ".u");
    out += ", \"v\": ";
    put_point3(out, sec.v, p + ".v");
    if (sec.known) {
      out += ",\n   \"known\": [";
      for (std::size_t j = 0; j < sec.known->size(); ++j) {
        out += j ? ",\n        {" : "{";
        put_polygon(out, (*sec.known)[j], p + ".known");
        out += "}";
      }
      out += "]";
    }
    out += ",\n   \"regions\": [";
    for (std::size_t j = 0; j < sec.regions.size(); ++j) {
      const Region& r = sec.regions[j];
      out += j ? ",\n        {" : "\n        {";
      out += "\"label\": " + std::to_string(r.label) + ",\n         ";
      put_polygon(out, r.shape, idx(p + ".regions", j));
      out += "}";
    }
    out += "]}";
  }
  out += "]}\n";
  return out;
}

void write_sections_json(const SectionSet& s, const std::string& path) {
  std::string text;
  try {
    text = sections_to_json(s);
  } catch (const InputError& e) {
    throw InputError(path, e.section_id, e.field, e.problem, e.hint);
  }
  // Write a sibling temporary, then rename: readers never see a half-written file.
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path, std::nullopt, "", "cannot open for writing",
                       "does the directory exist and is it writable?");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw InputError(path, std::nullopt, "", "write failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, std::nullopt, "", "cannot replace the file (rename failed)");
  }
}

}  // namespace xsect::sections
