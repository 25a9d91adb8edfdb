// Number <-> text for the diagnostic console, without <cstdio> (not freestanding): a decimal parser for
// `conf set` values and the shortest decimal that reads back to the same float for `conf get`. Also a
// whitespace tokenizer over a fixed buffer. Not RT; no heap. It must never read or write past the buffers
// it is given, and never accept a number with trailing junk.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

namespace focrt::fw::can {

// A read-only view of characters (<string_view> is not on the freestanding header list).
struct TextView {
  const char* ptr = nullptr;
  std::size_t len = 0;

  constexpr TextView() = default;
  constexpr TextView(const char* p, std::size_t n) : ptr(p), len(n) {}
  // From a string literal or any NUL-terminated text.
  constexpr TextView(const char* z) : ptr(z), len(0) {  // NOLINT: implicit on purpose, like string_view
    while (z[len] != '\0') ++len;
  }
  [[nodiscard]] constexpr std::size_t size() const { return len; }
  [[nodiscard]] constexpr bool empty() const { return len == 0; }
  [[nodiscard]] constexpr char operator[](std::size_t i) const { return ptr[i]; }
  [[nodiscard]] constexpr TextView substr(std::size_t pos, std::size_t n = ~std::size_t{0}) const {
    if (pos > len) pos = len;
    if (n > len - pos) n = len - pos;
    return {ptr + pos, n};
  }
  friend constexpr bool operator==(TextView a, TextView b) {
    if (a.len != b.len) return false;
    for (std::size_t i = 0; i < a.len; ++i) {
      if (a.ptr[i] != b.ptr[i]) return false;
    }
    return true;
  }
};

// Parses a whole token: [+-]digits[.digits][(e|E)[+-]digits], "nan", "inf"/"infinity", "true"/"false".
[[nodiscard]] inline std::optional<float> parse_float(TextView s) {
  if (s.empty()) return std::nullopt;
  auto lower_eq = [&](TextView a, TextView b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      char c = a[i];
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      if (c != b[i]) return false;
    }
    return true;
  };
  if (lower_eq(s, "true")) return 1.0f;
  if (lower_eq(s, "false")) return 0.0f;
  std::size_t i = 0;
  bool negative = false;
  if (s[i] == '+' || s[i] == '-') {
    negative = s[i] == '-';
    ++i;
  }
  const TextView rest = s.substr(i);
  if (lower_eq(rest, "nan")) return std::numeric_limits<float>::quiet_NaN();
  if (lower_eq(rest, "inf") || lower_eq(rest, "infinity")) {
    return negative ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
  }
  std::uint64_t mantissa = 0;
  int digits = 0;    // significant digits kept in the mantissa
  int exponent = 0;  // decimal exponent applied to the mantissa
  bool any = false;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
    any = true;
    if (digits < 19) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (mantissa != 0) ++digits;
    } else {
      ++exponent;  // digits beyond 19 only scale
    }
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
      any = true;
      if (digits < 19) {
        mantissa = mantissa * 10 + static_cast<std::uint64_t>(s[i] - '0');
        if (mantissa != 0) ++digits;
        --exponent;
      }
    }
  }
  if (!any) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) {
      exp_negative = s[i] == '-';
      ++i;
    }
    int e = 0;
    bool exp_any = false;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
      exp_any = true;
      if (e < 10000) e = e * 10 + (s[i] - '0');
    }
    if (!exp_any) return std::nullopt;
    exponent += exp_negative ? -e : e;
  }
  if (i != s.size()) return std::nullopt;
  // double arithmetic: far more precision than the float result needs (not RT, soft double on the MCU).
  double v = static_cast<double>(mantissa);
  if (mantissa != 0) {
    if (exponent > 400) exponent = 400;
    if (exponent < -400) exponent = -400;
    const double ten = 10.0;
    double scale = 1.0;
    const int n = exponent < 0 ? -exponent : exponent;
    for (int k = 0; k < n; ++k) scale *= ten;
    v = exponent < 0 ? v / scale : v * scale;
  }
  const float out = static_cast<float>(v);
  return negative ? -out : out;
}

namespace detail {

// Writes `v` (finite, > 0) with `precision` significant digits; returns the length or 0 if it won't fit.
inline std::size_t format_positive(double v, int precision, std::span<char> out) {
  int exp10 = 0;  // v = m · 10^exp10 with m in [1, 10)
  double m = v;
  while (m >= 10.0) {
    m /= 10.0;
    ++exp10;
  }
  while (m < 1.0) {
    m *= 10.0;
    --exp10;
  }
  // Integer of `precision` digits, rounded.
  std::uint64_t digits = 0;
  double scaled = m;
  for (int k = 1; k < precision; ++k) scaled *= 10.0;
  digits = static_cast<std::uint64_t>(scaled + 0.5);
  std::uint64_t limit = 1;
  for (int k = 0; k < precision; ++k) limit *= 10;
  if (digits >= limit) {  // rounding carried into a new digit (9.99 -> 10.0)
    digits /= 10;
    ++exp10;
  }
  char d[24];
  for (int k = precision - 1; k >= 0; --k) {
    d[k] = static_cast<char>('0' + digits % 10);
    digits /= 10;
  }
  int nd = precision;
  while (nd > 1 && d[nd - 1] == '0') --nd;  // trailing zeros carry no information
  char buf[40];
  std::size_t n = 0;
  if (exp10 >= -5 && exp10 < 10) {
    if (exp10 < 0) {
      buf[n++] = '0';
      buf[n++] = '.';
      for (int k = -1; k > exp10; --k) buf[n++] = '0';
      for (int k = 0; k < nd; ++k) buf[n++] = d[k];
    } else {
      for (int k = 0; k <= exp10; ++k) buf[n++] = k < nd ? d[k] : '0';
      if (nd > exp10 + 1) {
        buf[n++] = '.';
        for (int k = exp10 + 1; k < nd; ++k) buf[n++] = d[k];
      }
    }
  } else {
    buf[n++] = d[0];
    if (nd > 1) {
      buf[n++] = '.';
      for (int k = 1; k < nd; ++k) buf[n++] = d[k];
    }
    buf[n++] = 'e';
    int e = exp10;
    if (e < 0) {
      buf[n++] = '-';
      e = -e;
    }
    char eb[6];
    int ne = 0;
    do {
      eb[ne++] = static_cast<char>('0' + e % 10);
      e /= 10;
    } while (e > 0);
    while (ne > 0) buf[n++] = eb[--ne];
  }
  if (n > out.size()) return 0;
  for (std::size_t k = 0; k < n; ++k) out[k] = buf[k];
  return n;
}

inline std::size_t copy_text(TextView s, std::span<char> out) {
  if (s.size() > out.size()) return 0;
  for (std::size_t k = 0; k < s.size(); ++k) out[k] = s[k];
  return s.size();
}

}  // namespace detail

// The shortest decimal (<= 9 significant digits) that parse_float reads back as exactly `v`. Returns the
// number of characters written, 0 if `out` is too small.
[[nodiscard]] inline std::size_t format_float(float v, std::span<char> out) {
  if (std::isnan(v)) return detail::copy_text("nan", out);
  if (std::isinf(v)) return detail::copy_text(v < 0.0f ? "-inf" : "inf", out);
  if (v == 0.0f) return detail::copy_text(std::signbit(v) ? "-0" : "0", out);
  std::size_t lead = 0;
  if (v < 0.0f) {
    if (out.empty()) return 0;
    out[0] = '-';
    lead = 1;
  }
  const double a = static_cast<double>(std::fabs(v));
  char buf[40];
  for (int p = 1; p <= 9; ++p) {
    const std::size_t n = detail::format_positive(a, p, std::span<char>(buf));
    const auto back = parse_float(TextView(buf, n));
    if (p == 9 || (back && *back == std::fabs(v))) {
      if (lead + n > out.size()) return 0;
      for (std::size_t k = 0; k < n; ++k) out[lead + k] = buf[k];
      return lead + n;
    }
  }
  return 0;
}

// Splits `line` at spaces and tabs into at most out.size() tokens; returns how many (extra tokens are
// reported as out.size() + 1 so a caller can refuse them).
[[nodiscard]] inline std::size_t split_tokens(TextView line, std::span<TextView> out) {
  std::size_t n = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (n == out.size()) return out.size() + 1;
    out[n++] = line.substr(start, i - start);
  }
  return n;
}

}  // namespace focrt::fw::can
