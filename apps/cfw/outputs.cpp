#include "outputs.hpp"

#include <cfw/error.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cstdio>

namespace cfw::outputs {

namespace {

// Length of the UTF-8 sequence at text[at], 0 when it is not one (overlong forms, surrogates and
// code points above U+10FFFF included, as RFC 3629).
std::size_t utf8_length(const std::string& text, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return 1;
  std::size_t length = lead >= 0xC2 && lead <= 0xDF ? 2 : lead >= 0xE0 && lead <= 0xEF ? 3 : lead >= 0xF0 && lead <= 0xF4 ? 4 : 0;
  if (length == 0 || at + length > text.size()) return 0;
  for (std::size_t i = 1; i < length; ++i)
    if ((byte(at + i) & 0xC0) != 0x80) return 0;
  const unsigned char second = byte(at + 1);
  if ((lead == 0xE0 && second < 0xA0) || (lead == 0xED && second > 0x9F) || (lead == 0xF0 && second < 0x90) ||
      (lead == 0xF4 && second > 0x8F))
    return 0;
  return length;
}

bool valid_utf8(const std::string& text) {
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t length = utf8_length(text, at);
    if (length == 0) return false;
    at += length;
  }
  return true;
}

// Printable ASCII as is, every other byte as \xNN, for the message.
std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text)
    out += c >= 0x20 && c < 0x7F ? std::string(1, c) : fmt::format("\\x{:02X}", static_cast<unsigned char>(c));
  return out;
}

void check_text(const nlohmann::json& value, const std::string& field) {
  const auto refuse = [&](const std::string& where, const std::string& text) {
    throw InputError(fmt::format("cannot write the JSON output: {} is not valid UTF-8 text ('{}'); JSON holds Unicode text "
                                 "only: rename it",
                                 where.empty() ? "(top level)" : where, escaped(text)));
  };
  if (value.is_string() && !valid_utf8(value.get_ref<const std::string&>())) refuse(field, value.get<std::string>());
  if (value.is_object())
    for (const auto& [key, member] : value.items()) {
      const std::string where = field.empty() ? key : field + "." + key;
      if (!valid_utf8(key)) refuse(fmt::format("a key in {}", field.empty() ? "(top level)" : field), key);
      check_text(member, where);
    }
  if (value.is_array())
    for (std::size_t i = 0; i < value.size(); ++i) check_text(value[i], fmt::format("{}[{}]", field, i));
}

}  // namespace

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& value) { return value.empty() ? std::string("empty path: name a file or directory") : std::string(); },
      "PATH");
}

std::string json_text(const nlohmann::json& document) {
  check_text(document, "");
  return document.dump(2) + "\n";
}

void write_then_report(OutputTransaction& outputs, const std::function<void()>& write, const std::string& report) {
  try {
    write();
    outputs.commit();
  } catch (const InputError&) {
    std::fputs(report.c_str(), stdout);
    std::fflush(stdout);
    throw;
  }
  std::fputs(report.c_str(), stdout);
}

}  // namespace cfw::outputs
