#include "avp/util/text_proto.hpp"

#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include <google/protobuf/io/tokenizer.h>

namespace avp {

namespace {

class FirstErrorCollector final : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstErrorCollector(std::string_view source) : source_(source) {}

  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    if (error_.empty()) error_ = fmt::format("{}:{}:{}: error: {}", source_, line + 1, column + 1, message);
  }

  const std::string& error() const { return error_; }

 private:
  std::string source_;
  std::string error_;
};

}  // namespace

std::expected<void, std::string> parseTextProto(std::string_view text, std::string_view source_name,
                                                google::protobuf::Message& message,
                                                google::protobuf::TextFormat::ParseInfoTree* locations) {
  FirstErrorCollector errors(source_name);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  parser.AllowPartialMessage(true);  // presence is checked by each format's validator, with a better message
  if (locations != nullptr) parser.WriteLocationsTo(locations);
  if (!parser.ParseFromString(std::string(text), &message)) {
    if (!errors.error().empty()) return std::unexpected(errors.error());
    return std::unexpected(fmt::format("{}: not a valid {} text file", source_name, message.GetTypeName()));
  }
  return {};
}

std::expected<void, std::string> parseTextProtoFile(const std::filesystem::path& path,
                                                    google::protobuf::Message& message,
                                                    google::protobuf::TextFormat::ParseInfoTree* locations) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    return std::unexpected(fmt::format("{}: cannot open file ({})", path.string(),
                                       exists ? "permission denied or not a regular file" : "no such file"));
  }
  std::ostringstream content;
  content << in.rdbuf();
  return parseTextProto(content.str(), path.string(), message, locations);
}

TextLocations::TextLocations(const google::protobuf::TextFormat::ParseInfoTree* tree,
                             const google::protobuf::Descriptor* descriptor)
    : tree_(tree), descriptor_(descriptor) {}

const google::protobuf::FieldDescriptor* TextLocations::find(std::string_view field) const {
  if (tree_ == nullptr || descriptor_ == nullptr) return nullptr;
  return descriptor_->FindFieldByName(std::string(field));
}

SourceLocation TextLocations::of(std::string_view field, int index) const {
  const auto* descriptor = find(field);
  if (descriptor == nullptr) return {};
  const auto location = tree_->GetLocation(descriptor, descriptor->is_repeated() ? std::max(index, 0) : -1);
  if (location.line < 0) return {};
  return {location.line + 1, location.column + 1};
}

TextLocations TextLocations::nested(std::string_view field, int index) const {
  const auto* descriptor = find(field);
  if (descriptor == nullptr || descriptor->message_type() == nullptr) return {};
  const auto* subtree = tree_->GetTreeForNested(descriptor, descriptor->is_repeated() ? std::max(index, 0) : -1);
  return {subtree, descriptor->message_type()};
}

}  // namespace avp
