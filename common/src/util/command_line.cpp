#include "avp/util/command_line.hpp"

#include <charconv>
#include <cmath>
#include <fmt/format.h>

namespace avp {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  addFlag("help", "print this help and exit");
}

void CommandLine::addOption(const std::string& name, const std::string& value_name, const std::string& help,
                            std::optional<std::string> default_value) {
  options_[name] = {value_name.empty() ? "VALUE" : value_name, help, std::move(default_value)};
  option_order_.push_back(name);
}

void CommandLine::addFlag(const std::string& name, const std::string& help) {
  options_[name] = {"", help, std::nullopt};
  option_order_.push_back(name);
}

void CommandLine::addPositional(const std::string& name, const std::string& help, bool required) {
  positionals_.push_back({name, help, required});
}

std::expected<void, std::string> CommandLine::parse(int argc, const char* const* argv) {
  std::size_t next_positional = 0;
  bool only_positionals = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (!only_positionals && arg == "--") {
      only_positionals = true;
      continue;
    }
    if (!only_positionals && arg.starts_with("--")) {
      std::string name = arg.substr(2);
      std::optional<std::string> inline_value;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name.resize(eq);
      }
      const auto it = options_.find(name);
      if (it == options_.end()) {
        return std::unexpected(fmt::format("unknown option --{} (see {} --help)", name, program_));
      }
      if (it->second.value_name.empty()) {
        if (inline_value) return std::unexpected(fmt::format("option --{} takes no value", name));
        values_[name] = "true";
        if (name == "help") help_requested_ = true;
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= argc) {
          return std::unexpected(fmt::format("option --{} needs a value ({})", name, it->second.value_name));
        }
        inline_value = argv[++i];
      }
      values_[name] = *inline_value;
      continue;
    }
    if (!only_positionals && arg.size() > 1 && arg[0] == '-') {
      return std::unexpected(fmt::format("unknown option {} (options are spelt --name; see {} --help)", arg, program_));
    }
    if (next_positional >= positionals_.size()) {
      return std::unexpected(fmt::format("unexpected argument '{}' (see {} --help)", arg, program_));
    }
    positional_values_[positionals_[next_positional++].name] = arg;
  }
  if (help_requested_) return {};
  for (std::size_t i = next_positional; i < positionals_.size(); ++i) {
    if (positionals_[i].required) {
      return std::unexpected(fmt::format("missing argument {} (see {} --help)", positionals_[i].name, program_));
    }
  }
  return {};
}

std::optional<int> CommandLine::parseForMain(int argc, const char* const* argv) {
  if (auto ok = parse(argc, argv); !ok) {
    fmt::print(stderr, "{}: {}\n", program_, ok.error());
    return 64;
  }
  if (helpRequested()) {
    fmt::print("{}", help());
    return 0;
  }
  return std::nullopt;
}

std::string CommandLine::help() const {
  std::string usage = fmt::format("usage: {} [options]", program_);
  for (const auto& p : positionals_) usage += p.required ? " " + p.name : " [" + p.name + "]";
  std::string out = fmt::format("{}\n\n{}\n", usage, summary_);
  if (!positionals_.empty()) {
    out += "\narguments:\n";
    for (const auto& p : positionals_) out += fmt::format("  {:<26} {}\n", p.name, p.help);
  }
  out += "\noptions:\n";
  for (const auto& name : option_order_) {
    const Option& o = options_.at(name);
    const std::string left = o.value_name.empty() ? "--" + name : fmt::format("--{} {}", name, o.value_name);
    std::string line = fmt::format("  {:<26} {}", left, o.help);
    if (o.default_value) line += fmt::format(" (default: {})", *o.default_value);
    out += line + "\n";
  }
  return out;
}

std::optional<std::string> CommandLine::value(const std::string& name) const {
  if (const auto it = values_.find(name); it != values_.end()) return it->second;
  if (const auto it = options_.find(name); it != options_.end()) return it->second.default_value;
  return std::nullopt;
}

bool CommandLine::flag(const std::string& name) const { return values_.contains(name); }

std::optional<std::string> CommandLine::positional(const std::string& name) const {
  if (const auto it = positional_values_.find(name); it != positional_values_.end()) return it->second;
  return std::nullopt;
}

std::expected<double, std::string> CommandLine::number(const std::string& name) const {
  const auto text = value(name);
  if (!text) return std::unexpected(fmt::format("option --{} is required", name));
  double out = 0.0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), out);
  if (ec != std::errc() || end != text->data() + text->size() || !std::isfinite(out)) {
    return std::unexpected(fmt::format("option --{}: '{}' is not a finite number", name, *text));
  }
  return out;
}

std::expected<long long, std::string> CommandLine::integer(const std::string& name) const {
  const auto text = value(name);
  if (!text) return std::unexpected(fmt::format("option --{} is required", name));
  long long out = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), out);
  if (ec != std::errc() || end != text->data() + text->size()) {
    return std::unexpected(fmt::format("option --{}: '{}' is not an integer", name, *text));
  }
  return out;
}

}  // namespace avp
