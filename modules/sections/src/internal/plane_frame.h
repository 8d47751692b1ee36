#pragma once
// Private to xsect::sections: the in-plane frame of a plane given as A x + B y + C z + D = 0
// (CSL and .contour readers), and a whitespace tokenizer that knows its line numbers.
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "xsect/common/errors.h"
#include "xsect/common/geometry.h"

namespace xsect::sections::internal {

/// Deterministic orthonormal frame of the plane with normal direction N (finite, nonzero).
/// The normal's sign is canonical: the largest |component| (first on ties) is positive, so
/// parallel planes get identical n, u, v whatever the sign or scale of N. `flipped` says
/// n points against N. N is first divided by that component (correctly rounded, so
/// proportional inputs give identical values), then normalised once in double.
/// u = the coordinate axis least aligned with n, made orthogonal to n; v = n x u.
struct PlaneFrame {
  Vector3 n, u, v;
  bool flipped = false;
};

inline PlaneFrame canonical_frame(const Vector3& N) {
  const double c[3] = {N.x, N.y, N.z};
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(c[i]) > std::fabs(c[k])) k = i;
  const double s = c[k];
  Vector3 m{N.x / s, N.y / s, N.z / s};
  const Vector3 n = (1.0 / norm(m)) * m;
  const double a[3] = {std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)};
  int j = 0;
  for (int i = 1; i < 3; ++i)
    if (a[i] < a[j]) j = i;
  Vector3 e{j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0, j == 2 ? 1.0 : 0.0};
  Vector3 u = e - dot(e, n) * n;
  u = (1.0 / norm(u)) * u;
  const Vector3 v = cross(n, u);
  return {n, u, v, s < 0};
}

/// Reads a text file as whitespace-separated tokens, remembering each token's line.
/// Errors are InputError "file: line N: problem".
class Tokens {
 public:
  explicit Tokens(const std::string& path) : file_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, std::nullopt, "", "cannot open file for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
  }

  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }

  [[noreturn]] void fail(const std::string& problem, std::optional<std::string> section = {},
                         const std::string& hint = {}) const {
    throw InputError(file_, std::move(section), "line " + std::to_string(line_), problem, hint);
  }

  /// The next token; `what` names it in the error if the file ends early.
  std::string next(const std::string& what) {
    skip_space();
    if (pos_ >= text_.size()) fail("file ends early: expected " + what, {}, "truncated file?");
    const std::size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(b, pos_ - b);
  }

  double next_double(const std::string& what) {
    const std::string t = next(what);
    char* end = nullptr;
    const double d = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) fail("expected a number for " + what + ", got '" + t + "'");
    if (!std::isfinite(d)) fail(what + " is not finite ('" + t + "')");
    return d;
  }

  long long next_int(const std::string& what, long long lo, long long hi) {
    const std::string t = next(what);
    return to_int(t, what, lo, hi);
  }

  long long to_int(const std::string& t, const std::string& what, long long lo, long long hi) const {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE)
      fail("expected an integer for " + what + ", got '" + t + "'");
    if (v < lo || v > hi)
      fail(what + " = " + t + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

 private:
  static bool is_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v'; }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string file_, text_;
  std::size_t pos_ = 0, line_ = 1;
};

/// Distinct label colours: a fixed palette, then golden-ratio hues.
inline std::array<double, 3> label_color(std::size_t i) {
  static const double pal[][3] = {{0.85, 0.20, 0.20}, {0.20, 0.55, 0.85}, {0.30, 0.70, 0.30},
                                  {0.95, 0.65, 0.10}, {0.60, 0.35, 0.75}, {0.10, 0.70, 0.70},
                                  {0.90, 0.45, 0.65}, {0.55, 0.45, 0.25}, {0.60, 0.60, 0.60},
                                  {0.75, 0.75, 0.15}};
  const std::size_t np = sizeof pal / sizeof pal[0];
  if (i < np) return {pal[i][0], pal[i][1], pal[i][2]};
  const double h = std::fmod(0.13 + 0.618033988749895 * static_cast<double>(i), 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  const double s = 0.65, l = 0.35;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = 1, g = x; break;
    case 1: r = x, g = 1; break;
    case 2: g = 1, b = x; break;
    case 3: g = x, b = 1; break;
    case 4: r = x, b = 1; break;
    default: r = 1, b = x; break;
  }
  return {l + s * r * (1 - l), l + s * g * (1 - l), l + s * b * (1 - l)};
}

}  // namespace xsect::sections::internal
