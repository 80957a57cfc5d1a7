#pragma once

#include <expected>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace avp {

// A small GNU-style parser for the processes' and tools' flags:
// `--name value`, `--name=value`, boolean `--flag`, positionals, `--help`.
// Errors name the flag and say what was expected.
class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);

  // An option that takes a value; `default_value` is shown in --help and
  // returned when the option is absent.
  void addOption(const std::string& name, const std::string& value_name, const std::string& help,
                 std::optional<std::string> default_value = std::nullopt);
  void addFlag(const std::string& name, const std::string& help);
  void addPositional(const std::string& name, const std::string& help, bool required = true);

  std::expected<void, std::string> parse(int argc, const char* const* argv);
  // For a main: parses, and returns the exit status when the program should
  // stop here — 0 after printing --help, 64 after printing a usage error.
  std::optional<int> parseForMain(int argc, const char* const* argv);

  bool helpRequested() const { return help_requested_; }
  std::string help() const;

  std::optional<std::string> value(const std::string& name) const;
  bool flag(const std::string& name) const;
  std::optional<std::string> positional(const std::string& name) const;

  // The option's value converted, or an error naming the option.
  std::expected<double, std::string> number(const std::string& name) const;
  std::expected<long long, std::string> integer(const std::string& name) const;

 private:
  struct Option {
    std::string value_name;  // empty for a flag
    std::string help;
    std::optional<std::string> default_value;
  };
  struct Positional {
    std::string name;
    std::string help;
    bool required;
  };

  std::string program_;
  std::string summary_;
  std::map<std::string, Option> options_;
  std::vector<std::string> option_order_;
  std::vector<Positional> positionals_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::string> positional_values_;
  bool help_requested_ = false;
};

}  // namespace avp
