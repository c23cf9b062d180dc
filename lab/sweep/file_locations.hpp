// Where a protobuf text-format file set each field ("path:line:column"), for
// errors found after parsing: experiment files (lab/sweep/experiment.cpp) and
// their tune sections (lab/tune/tune_spec.cpp) report the same way.
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/text_format.h>

#include <string>
#include <utility>
#include <vector>

namespace ffteleop {

class FileLocations {
 public:
  // `root`: the descriptor of the file's top message.
  FileLocations(std::string path, const google::protobuf::Descriptor* root)
      : path_(std::move(path)), root_(root) {}

  google::protobuf::TextFormat::ParseInfoTree* tree() { return &tree_; }
  const std::string& path() const { return path_; }

  // `chain`: (field name, index or -1) from the top message down; the
  // deepest field of the chain that the file set, or the path alone.
  std::string at(const std::vector<std::pair<const char*, int>>& chain) const {
    const google::protobuf::Descriptor* type = root_;
    const google::protobuf::TextFormat::ParseInfoTree* node = &tree_;
    google::protobuf::TextFormat::ParseLocation location;
    for (std::size_t i = 0; i < chain.size() && node != nullptr && type != nullptr; ++i) {
      const google::protobuf::FieldDescriptor* field = type->FindFieldByName(chain[i].first);
      if (field == nullptr) break;
      const google::protobuf::TextFormat::ParseLocation here =
          node->GetLocation(field, chain[i].second);
      if (here.line >= 0) location = here;
      node = node->GetTreeForNested(field, chain[i].second);
      type = field->message_type();
    }
    if (location.line < 0) return path_;
    return path_ + ":" + std::to_string(location.line + 1) + ":" +
           std::to_string(location.column + 1);
  }

  // The subtree of a message field of the top message (nullptr if not set).
  const google::protobuf::TextFormat::ParseInfoTree* nested(const char* name) const {
    const google::protobuf::FieldDescriptor* field = root_->FindFieldByName(name);
    return tree_.GetTreeForNested(field, -1);
  }

 private:
  std::string path_;
  const google::protobuf::Descriptor* root_;
  google::protobuf::TextFormat::ParseInfoTree tree_;
};

}  // namespace ffteleop
