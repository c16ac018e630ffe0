#include "transport/governance.h"

#include <fnmatch.h>

#include <cctype>
#include <stdexcept>
#include <string_view>

namespace hilnet {

namespace {

std::string without_comments(const std::string& xml) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const std::size_t open = xml.find("<!--", at);
    out.append(xml, at, open == std::string::npos ? std::string::npos : open - at);
    if (open == std::string::npos) return out;
    const std::size_t close = xml.find("-->", open + 4);
    if (close == std::string::npos) return out;  // an unterminated comment hides the rest
    at = close + 3;
  }
}

std::string trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

// The contents of every <tag ...>...</tag> in `xml`, in order. The
// governance schema never nests an element in one of its own name.
std::vector<std::string_view> elements(std::string_view xml, const std::string& tag) {
  std::vector<std::string_view> out;
  const std::string open = "<" + tag, close = "</" + tag + ">";
  std::size_t at = 0;
  while ((at = xml.find(open, at)) != std::string_view::npos) {
    const std::size_t after = at + open.size();
    if (after >= xml.size() || (xml[after] != '>' && xml[after] != '/' && !std::isspace(static_cast<unsigned char>(xml[after])))) {
      at = after;  // <tag_longer>
      continue;
    }
    const std::size_t gt = xml.find('>', after);
    if (gt == std::string_view::npos) break;
    if (xml[gt - 1] == '/') {  // <tag/>
      out.emplace_back();
      at = gt + 1;
      continue;
    }
    const std::size_t end = xml.find(close, gt + 1);
    if (end == std::string_view::npos) break;
    out.push_back(xml.substr(gt + 1, end - gt - 1));
    at = end + close.size();
  }
  return out;
}

std::string text_of(std::string_view xml, const std::string& tag, const std::string& fallback = "") {
  const auto found = elements(xml, tag);
  return found.empty() ? fallback : trimmed(found.front());
}

long domain_number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  long v = -1;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
  }
  if (text.empty() || used != text.size() || v < 0) throw std::runtime_error(what + ": domain id '" + text + "' is not a number");
  return v;
}

}  // namespace

Governance::Governance(const std::string& xml, const std::string& what) {
  const std::string text = without_comments(xml);
  for (std::string_view rule : elements(text, "domain_rule")) {
    DomainRule r;
    for (std::string_view domains : elements(rule, "domains")) {
      for (std::string_view id : elements(domains, "id")) {
        const long v = domain_number(trimmed(id), what);
        r.domains.push_back({v, v});
      }
      for (std::string_view range : elements(domains, "id_range")) {
        const std::string min = text_of(range, "min", "0"), max = text_of(range, "max");
        r.domains.push_back({domain_number(min, what), max.empty() ? 0x7FFFFFFFL : domain_number(max, what)});
      }
    }
    r.rtps = text_of(rule, "rtps_protection_kind", "NONE");
    for (std::string_view topic : elements(rule, "topic_rule")) {
      r.topics.push_back({text_of(topic, "topic_expression"), text_of(topic, "metadata_protection_kind", "NONE"),
                          text_of(topic, "data_protection_kind", "NONE")});
    }
    rules_.push_back(std::move(r));
  }
  if (rules_.empty()) throw std::runtime_error(what + ": no domain_rule");
}

std::optional<TopicProtection> Governance::protection(int domain, const std::string& topic) const {
  for (const DomainRule& r : rules_) {
    bool holds = false;
    for (const DomainRange& d : r.domains) holds = holds || (d.min <= domain && domain <= d.max);
    if (!holds) continue;
    for (const TopicRule& t : r.topics) {
      if (::fnmatch(t.expression.c_str(), topic.c_str(), 0) == 0) return TopicProtection{r.rtps, t.metadata, t.data};
    }
    return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace hilnet
