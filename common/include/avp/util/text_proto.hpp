#pragma once

#include <expected>
#include <filesystem>
#include <string>
#include <string_view>

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

namespace avp {

// 1-based; 0 when unknown (a field that the file does not set).
struct SourceLocation {
  int line = 0;
  int column = 0;
};

// Parses a text-format protobuf file into `message`. Unknown fields, bad
// values and syntax errors fail with "FILE:LINE:COLUMN: what". When
// `locations` is given it receives where each field was written, so that later
// semantic checks can point at the line too.
std::expected<void, std::string> parseTextProtoFile(const std::filesystem::path& path,
                                                    google::protobuf::Message& message,
                                                    google::protobuf::TextFormat::ParseInfoTree* locations = nullptr);

// Same, from a string; `source_name` stands for the file name in errors.
std::expected<void, std::string> parseTextProto(std::string_view text, std::string_view source_name,
                                                google::protobuf::Message& message,
                                                google::protobuf::TextFormat::ParseInfoTree* locations = nullptr);

// Looks fields of one parsed message up by name in a ParseInfoTree. A
// default-constructed one (no tree) answers "unknown" everywhere, which lets
// validation run on messages that did not come from a file.
class TextLocations {
 public:
  TextLocations() = default;
  TextLocations(const google::protobuf::TextFormat::ParseInfoTree* tree,
                const google::protobuf::Descriptor* descriptor);

  // Where `field` (element `index` when repeated) was written.
  SourceLocation of(std::string_view field, int index = -1) const;
  // The locations inside a nested message field.
  TextLocations nested(std::string_view field, int index = -1) const;

 private:
  const google::protobuf::FieldDescriptor* find(std::string_view field) const;

  const google::protobuf::TextFormat::ParseInfoTree* tree_ = nullptr;
  const google::protobuf::Descriptor* descriptor_ = nullptr;
};

}  // namespace avp
