#include "pipescan/wire/schema.h"

#include <set>
#include <string>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include "wire/pipescan.pb.h"

namespace pipescan::wire {
namespace {

// Adds `file` after its dependencies (the order protoc's --include_imports writes), once.
void addWithDependencies(const google::protobuf::FileDescriptor& file, std::set<std::string>& added,
                         google::protobuf::FileDescriptorSet& set) {
  if (!added.insert(file.name()).second) return;
  for (int i = 0; i < file.dependency_count(); ++i) {
    addWithDependencies(*file.dependency(i), added, set);
  }
  file.CopyTo(set.add_file());
}

}  // namespace

std::string schemaFileDescriptorSet() {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> added;
  addWithDependencies(*RingScan::descriptor()->file(), added, set);
  return set.SerializeAsString();
}

}  // namespace pipescan::wire
