#include "common/untrusted_text.h"

#include <cstdint>
#include <cstdio>

namespace hilnet::untrusted {

namespace {

// The code point of a valid UTF-8 sequence at text[i], and its length; 0 when
// the bytes there are not one (overlong, truncated, a stray continuation).
int decode(std::string_view text, std::size_t i, char32_t& cp) noexcept {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char lead = b(0);
  int len = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xE ? 3 : (lead >> 3) == 0x1E ? 4 : 0;
  if (len == 0 || i + static_cast<std::size_t>(len) > text.size()) return 0;
  cp = len == 1 ? lead : len == 2 ? lead & 0x1F : len == 3 ? lead & 0x0F : lead & 0x07;
  for (int k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3F);
  }
  static constexpr char32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};
  return cp < kSmallest[len] ? 0 : len;
}

// Every piece of text as it is, or a byte as \xNN; `special` may encode an
// ASCII character of its own (a quote) and returns whether it did.
template <typename Special>
std::string encode(std::string_view text, Special special) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const int len = decode(text, i, cp);
    if (len > 0 && shows_as_is(cp)) {
      if (len > 1 || !special(static_cast<char>(cp), out)) out.append(text.substr(i, static_cast<std::size_t>(len)));
      i += static_cast<std::size_t>(len);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(text[i]));
      out += hex;
      ++i;
    }
  }
  return out;
}

}  // namespace

bool shows_as_is(char32_t cp) noexcept {
  if (cp < 0x20 || (cp >= 0x7F && cp < 0xA0)) return false;     // C0, DEL, C1
  if (cp >= 0xD800 && cp <= 0xDFFF) return false;                // surrogates
  if ((cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069) || cp == 0x200E || cp == 0x200F ||
      cp == 0x061C) {
    return false;  // bidirectional marks, overrides and isolates
  }
  return cp <= 0x10FFFF;
}

std::string for_terminal(std::string_view text) {
  return encode(text, [](char, std::string&) { return false; });
}

std::string for_yaml_quoted(std::string_view text) {
  return "\"" + encode(text, [](char c, std::string& out) {
           if (c != '"' && c != '\\') return false;
           out += '\\';
           out += c;
           return true;
         }) + "\"";
}

std::string for_gnuplot(std::string_view text) {
  return "'" + encode(text, [](char c, std::string& out) {
           if (c != '\'') return false;
           out += "''";
           return true;
         }) + "'";
}

std::string for_html(std::string_view text) {
  return encode(text, [](char c, std::string& out) {
    switch (c) {
      case '&': out += "&amp;"; return true;
      case '<': out += "&lt;"; return true;
      case '>': out += "&gt;"; return true;
      case '"': out += "&quot;"; return true;
      case '\'': out += "&#39;"; return true;
      default: return false;
    }
  });
}

}  // namespace hilnet::untrusted
