// Topics, schema names and the FileDescriptorSet that MCAP recordings embed.
#include <catch2/catch.hpp>

#include <array>
#include <memory>
#include <string_view>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/schema.h"
#include "wire/pipescan.pb.h"
#include "wire_test_data.h"

namespace wire = pipescan::wire;
namespace gpb = google::protobuf;

TEST_CASE("no topic is a prefix of another (ZeroMQ subscriptions match prefixes)") {
  const std::array<std::string_view, 3> topics{wire::kRingTopic, wire::kStatusTopic,
                                               wire::kMarkTopic};
  for (std::string_view a : topics) {
    CHECK_FALSE(a.empty());
    for (std::string_view b : topics) {
      if (a == b) continue;
      CHECK_FALSE(b.substr(0, a.size()) == a);
    }
  }
}

TEST_CASE("the schema names are the messages' full names") {
  CHECK(wire::kRingSchemaName == wire::RingScan::descriptor()->full_name());
  CHECK(wire::kStatusSchemaName == wire::Status::descriptor()->full_name());
  CHECK(wire::kMarkSchemaName == wire::Mark::descriptor()->full_name());
}

TEST_CASE("the FileDescriptorSet alone lets a reader decode a recorded ring") {
  gpb::FileDescriptorSet set;
  REQUIRE(set.ParseFromString(wire::schemaFileDescriptorSet()));
  REQUIRE(set.file_size() == 1);
  CHECK(set.file(0).package() == "pipescan.wire");

  // A pool built only from the set, as an MCAP reader in another program would.
  gpb::DescriptorPool pool;
  for (const gpb::FileDescriptorProto& file : set.file()) REQUIRE(pool.BuildFile(file) != nullptr);
  for (std::string_view name :
       {wire::kRingSchemaName, wire::kStatusSchemaName, wire::kMarkSchemaName}) {
    CHECK(pool.FindMessageTypeByName(std::string(name)) != nullptr);
  }
  const gpb::Descriptor* ringType = pool.FindMessageTypeByName(std::string(wire::kRingSchemaName));
  REQUIRE(ringType != nullptr);

  const auto ring = wire::test::syntheticRing({.rayCount = 500, .seed = 11});
  wire::RingEncoder encoder;
  const std::string payload =
      encoder.encode(ring, {.sequence = 5, .publishTimeNs = 6, .sessionId = 7});
  gpb::DynamicMessageFactory factory(&pool);
  std::unique_ptr<gpb::Message> message(factory.GetPrototype(ringType)->New());
  REQUIRE(message->ParseFromString(payload));
  const gpb::Reflection* reflection = message->GetReflection();
  CHECK(reflection->GetUInt64(*message, ringType->FindFieldByName("sequence")) == 5);
  CHECK(reflection->GetUInt32(*message, ringType->FindFieldByName("ray_count")) == 500);
  const gpb::FieldDescriptor* x = ringType->FindFieldByName("x_mm");
  REQUIRE(x != nullptr);
  CHECK(x->number() == 20);
  int valid = 0;
  for (const auto& point : ring.points) valid += point.valid ? 1 : 0;
  CHECK(reflection->FieldSize(*message, x) == valid);
  CHECK(reflection->GetUnknownFields(*message).empty());
}
