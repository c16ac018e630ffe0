// Text from outside hilnet (the wire, a peer, a file) on its way to a
// person: one rule for what may pass as it is, and one encoder for each
// place it goes. Every name, unit or result a peer sent goes through here
// before a terminal, a log, a plot or a page shows it.
#pragma once

#include <string>
#include <string_view>

namespace hilnet::untrusted {

// Whether a code point may be shown as it is: printable, not a control (C0,
// DEL, C1), not a bidirectional override or isolate (which reorder what a
// terminal or a page shows), not a surrogate or beyond U+10FFFF.
bool shows_as_is(char32_t cp) noexcept;

// For a terminal or a log line: valid UTF-8 whose code points show as they
// are is kept (a µ stays a µ); every other byte becomes \xNN.
std::string for_terminal(std::string_view text);

// For a double-quoted YAML scalar (hilnet echo): as for_terminal, with '"'
// and '\' escaped; the quotes included.
std::string for_yaml_quoted(std::string_view text);

// For a single-quoted gnuplot string: as for_terminal, with '\'' doubled;
// the quotes included.
std::string for_gnuplot(std::string_view text);

// For HTML text and attribute values: as for_terminal, with & < > " ' as
// character references.
std::string for_html(std::string_view text);

}  // namespace hilnet::untrusted
