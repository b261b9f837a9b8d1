#pragma once

#include <string>

namespace pipescan::wire {

/// The serialized google.protobuf.FileDescriptorSet of src/wire/pipescan.proto and its
/// dependencies (none today), dependencies first: what an MCAP file stores as the data of a
/// schema with encoding "protobuf" (kMcapSchemaEncoding), so that any reader can decode the
/// recorded messages without the .proto. The same bytes serve all three schema names.
/// Thread-safe; built on every call (call it once per file).
std::string schemaFileDescriptorSet();

}  // namespace pipescan::wire
