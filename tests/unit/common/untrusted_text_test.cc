// One rule for text from outside, one encoder per output (common/untrusted_text.h).
#include "common/untrusted_text.h"

#include <gtest/gtest.h>

namespace hilnet::untrusted {
namespace {

TEST(UntrustedText, AMicroStaysAMicroAndControlsAreShownAsBytes) {
  EXPECT_EQ(for_terminal("5 \xc2\xb5m"), "5 \xc2\xb5m");                        // µ, U+00B5
  EXPECT_EQ(for_terminal("evil\033]0;owned\007"), "evil\\x1b]0;owned\\x07");  // an OSC title change
  EXPECT_EQ(for_terminal("\xc2\x9b" "2J"), "\\xc2\\x9b2J");                    // C1 CSI, UTF-8 encoded
  EXPECT_EQ(for_terminal("\x9b" "2J"), "\\x9b2J");                             // a lone 8-bit CSI byte
  EXPECT_EQ(for_terminal("a\xe2\x80\xaet"), "a\\xe2\\x80\\xaet");              // U+202E, right-to-left override
  EXPECT_EQ(for_terminal("\xc0\xaf"), "\\xc0\\xaf");                           // an overlong '/'
  EXPECT_EQ(for_terminal("\xe2\x82"), "\\xe2\\x82");                           // cut short
  EXPECT_EQ(for_terminal("\xed\xa0\x80"), "\\xed\\xa0\\x80");                  // a surrogate
}

TEST(UntrustedText, EachOutputEscapesItsOwnQuotes) {
  EXPECT_EQ(for_yaml_quoted("a\"b\\c\n"), "\"a\\\"b\\\\c\\x0a\"");
  EXPECT_EQ(for_gnuplot("it's \xc2\xb5s\n"), "'it''s \xc2\xb5s\\x0a'");
  EXPECT_EQ(for_html("<img src=x onerror='a'>&\""), "&lt;img src=x onerror=&#39;a&#39;&gt;&amp;&quot;");
  EXPECT_EQ(for_html("\xc2\xb5s\033"), "\xc2\xb5s\\x1b");
}

}  // namespace
}  // namespace hilnet::untrusted
