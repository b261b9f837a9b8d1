// Status, mark and control messages: round trips, version rules, garbage, and the control
// channel's request validation.
#include <catch2/catch.hpp>

#include <string>

#include <opencv2/core.hpp>

#include "pipescan/wire/control.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/raw_frame_set.h"
#include "pipescan/wire/wire_error.h"
#include "wire/pipescan.pb.h"
#include "wire_test_data.h"

namespace wire = pipescan::wire;

namespace {

wire::DaemonStatus sampleStatus() {
  wire::DaemonStatus status;
  status.sequence = 77;
  status.timeNs = 9'876'543'210'123;
  status.uptimeS = 3601.25;
  status.state = "scanning";
  status.health = "stereo queue full 3 times in the last second";
  status.source = "sim defects_300";
  status.stages.push_back({"capture", 30.0, 1, 4, 100'000, 2, 12.5, 0.01});
  status.stages.push_back({"stereo", 29.5, 3, 4, 99'990, 7, 88.0, 0.02});
  status.framesCaptured = 100'002;
  status.ringsPublished = 99'983;
  status.publishDropped = 5;
  status.distanceMm = 12'345.678;
  status.diameterMm = 300.004;
  status.ovalityPct = 0.25;
  status.laserPlane = {true, Eigen::Vector3d(0.01, -0.02, 0.9997).normalized(), 150.5, 0.03};
  status.recorder = {true,
                     false,
                     "/var/lib/pipescan/run-0001.mcap",
                     1ull << 40,
                     1'000'000,
                     3,
                     "disk space below 500 MB on /var/lib/pipescan",
                     400ull << 20};
  status.sessionId = 0xDEADBEEFCAFEF00Dull;
  status.lastRingSequence = 99'982;
  status.marks = 4;
  return status;
}

void checkSame(const wire::DaemonStatus& a, const wire::DaemonStatus& b) {
  CHECK(a.sequence == b.sequence);
  CHECK(a.timeNs == b.timeNs);
  CHECK(a.uptimeS == b.uptimeS);
  CHECK(a.state == b.state);
  CHECK(a.health == b.health);
  CHECK(a.source == b.source);
  REQUIRE(a.stages.size() == b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    CHECK(a.stages[i].name == b.stages[i].name);
    CHECK(a.stages[i].fps == b.stages[i].fps);
    CHECK(a.stages[i].queueDepth == b.stages[i].queueDepth);
    CHECK(a.stages[i].queueCapacity == b.stages[i].queueCapacity);
    CHECK(a.stages[i].processed == b.stages[i].processed);
    CHECK(a.stages[i].dropped == b.stages[i].dropped);
    CHECK(a.stages[i].busyPct == b.stages[i].busyPct);
    CHECK(a.stages[i].lastProgressAgeS == b.stages[i].lastProgressAgeS);
  }
  CHECK(a.framesCaptured == b.framesCaptured);
  CHECK(a.ringsPublished == b.ringsPublished);
  CHECK(a.publishDropped == b.publishDropped);
  CHECK(a.distanceMm == b.distanceMm);
  CHECK(a.diameterMm == b.diameterMm);
  CHECK(a.ovalityPct == b.ovalityPct);
  CHECK(a.laserPlane.known == b.laserPlane.known);
  CHECK(a.laserPlane.normal == b.laserPlane.normal);
  CHECK(a.laserPlane.offsetMm == b.laserPlane.offsetMm);
  CHECK(a.laserPlane.residualMm == b.laserPlane.residualMm);
  CHECK(a.recorder.enabled == b.recorder.enabled);
  CHECK(a.recorder.logging == b.recorder.logging);
  CHECK(a.recorder.currentFile == b.recorder.currentFile);
  CHECK(a.recorder.bytesWritten == b.recorder.bytesWritten);
  CHECK(a.recorder.messagesWritten == b.recorder.messagesWritten);
  CHECK(a.recorder.filesWritten == b.recorder.filesWritten);
  CHECK(a.recorder.stoppedReason == b.recorder.stoppedReason);
  CHECK(a.recorder.freeBytes == b.recorder.freeBytes);
  CHECK(a.sessionId == b.sessionId);
  CHECK(a.lastRingSequence == b.lastRingSequence);
  CHECK(a.marks == b.marks);
}

}  // namespace

TEST_CASE("a status survives encode and decode") {
  const wire::DaemonStatus status = sampleStatus();
  checkSame(status, wire::decodeStatus(wire::encodeStatus(status)));
  checkSame(wire::DaemonStatus{}, wire::decodeStatus(wire::encodeStatus(wire::DaemonStatus{})));
}

TEST_CASE("a status follows the version rules") {
  wire::Status message;
  REQUIRE(message.ParseFromString(wire::encodeStatus(sampleStatus())));
  SECTION("a newer minor with an unknown field decodes") {
    message.mutable_version()->set_minor(4);
    std::string payload = message.SerializeAsString();
    wire::test::appendLengthDelimited(payload, 200, "battery: 87 %");
    checkSame(sampleStatus(), wire::decodeStatus(payload));
  }
  SECTION("another major is refused") {
    message.mutable_version()->set_major(3);
    CHECK_THROWS_WITH(wire::decodeStatus(message.SerializeAsString()),
                      "status of wire version 3.x; this build decodes 1.x: update pipescan");
  }
  SECTION("no version is refused") {
    message.clear_version();
    CHECK_THROWS_AS(wire::decodeStatus(message.SerializeAsString()), wire::WireError);
  }
}

TEST_CASE("a position mark survives encode and decode") {
  const wire::PositionMark mark{.sequence = 3,
                                .timeNs = 123'456'789,
                                .distanceMm = 4567.25,
                                .label = "Schacht 7 – Abzweig",
                                .sessionId = 99};
  const wire::PositionMark decoded = wire::decodeMark(wire::encodeMark(mark));
  CHECK(decoded.sequence == mark.sequence);
  CHECK(decoded.timeNs == mark.timeNs);
  CHECK(decoded.distanceMm == mark.distanceMm);
  CHECK(decoded.label == mark.label);
  CHECK(decoded.sessionId == mark.sessionId);

  wire::Mark message;
  REQUIRE(message.ParseFromString(wire::encodeMark(mark)));
  message.mutable_version()->set_major(2);
  CHECK_THROWS_WITH(wire::decodeMark(message.SerializeAsString()),
                    Catch::Contains("mark of wire version 2.x"));
}

TEST_CASE("control requests and replies survive encode and decode") {
  for (const wire::ControlRequest& request :
       {wire::ControlRequest{wire::Command::Start, ""},
        wire::ControlRequest{wire::Command::Stop, ""},
        wire::ControlRequest{wire::Command::Mark, "joint 12, root intrusion"},
        wire::ControlRequest{wire::Command::Status, ""},
        wire::ControlRequest{static_cast<wire::Command>(9), ""}}) {
    const wire::ControlRequest decoded =
        wire::decodeControlRequest(wire::encodeControlRequest(request));
    CHECK(decoded.command == request.command);
    CHECK(decoded.label == request.label);
  }

  SECTION("a reply with status") {
    const wire::ControlReply reply{true, "marked \"joint 12\" at 4567.3 mm", sampleStatus(),
                                   4567.25};
    const wire::ControlReply decoded = wire::decodeControlReply(wire::encodeControlReply(reply));
    CHECK(decoded.ok);
    CHECK(decoded.message == reply.message);
    CHECK(decoded.markDistanceMm == reply.markDistanceMm);
    REQUIRE(decoded.status.has_value());
    checkSame(*reply.status, *decoded.status);
  }
  SECTION("a refusal without status") {
    const wire::ControlReply reply{false, "no command given", std::nullopt, 0.0};
    const wire::ControlReply decoded = wire::decodeControlReply(wire::encodeControlReply(reply));
    CHECK_FALSE(decoded.ok);
    CHECK(decoded.message == reply.message);
    CHECK_FALSE(decoded.status.has_value());
  }
}

TEST_CASE("control garbage gives a WireError, not a crash") {
  const std::string garbage[] = {std::string("\xff\xff\xff\xff", 4), std::string("\x0a\x05", 2),
                                 "hello, daemon", std::string(), std::string(1, '\0')};
  for (const std::string& bytes : garbage) {
    CHECK_THROWS_AS(wire::decodeControlRequest(bytes), wire::WireError);
    CHECK_THROWS_AS(wire::decodeControlReply(bytes), wire::WireError);
    CHECK_THROWS_AS(wire::decodeStatus(bytes), wire::WireError);
    CHECK_THROWS_AS(wire::decodeMark(bytes), wire::WireError);
  }
  // A label that is not UTF-8 (protobuf 3 strings must be) is refused when decoding.
  CHECK_THROWS_WITH(
      wire::decodeControlRequest(wire::encodeControlRequest({wire::Command::Mark, "bad \xff"})),
      Catch::Contains("is not a valid protobuf"));
  // A request of a future major version is refused before its content is trusted.
  wire::ControlCommand message;
  message.mutable_version()->set_major(2);
  message.set_command(wire::ControlCommand::MARK);
  CHECK_THROWS_WITH(wire::decodeControlRequest(message.SerializeAsString()),
                    Catch::Contains("control request of wire version 2.x"));
}

TEST_CASE("control requests are validated") {
  using wire::Command;
  const auto problem = [](Command command, std::string label) {
    return wire::validateControlRequest({command, std::move(label)});
  };
  CHECK_FALSE(problem(Command::Start, "").has_value());
  CHECK_FALSE(problem(Command::Stop, "").has_value());
  CHECK_FALSE(problem(Command::Status, "").has_value());
  CHECK_FALSE(problem(Command::Mark, "manhole 3").has_value());
  CHECK_FALSE(problem(Command::Mark, "Muffe bei 12 Uhr – Wurzeleinwuchs").has_value());
  CHECK_FALSE(problem(Command::Mark, std::string(wire::kMaxLabelLength, 'x')).has_value());
  // 64 characters of two bytes each: the limit counts characters, not bytes.
  std::string umlauts;
  for (std::size_t i = 0; i < wire::kMaxLabelLength; ++i) umlauts += "ü";
  CHECK_FALSE(problem(Command::Mark, umlauts).has_value());

  CHECK_THAT(problem(Command::Unspecified, "").value_or(""), Catch::Contains("no command"));
  CHECK_THAT(problem(static_cast<Command>(9), "").value_or(""),
             Catch::Contains("unknown command 9"));
  CHECK_THAT(problem(Command::Mark, "").value_or(""), Catch::Contains("MARK needs a label"));
  CHECK_THAT(problem(Command::Mark, "   ").value_or(""), Catch::Contains("MARK needs a label"));
  CHECK_THAT(problem(Command::Mark, std::string(wire::kMaxLabelLength + 1, 'x')).value_or(""),
             Catch::Contains("has 65 characters, too long"));
  CHECK_THAT(problem(Command::Mark, "tab\there").value_or(""),
             Catch::Contains("control character (code 9) at character 4"));
  CHECK_THAT(problem(Command::Mark, "bell\x7f").value_or(""),
             Catch::Contains("control character (code 127)"));
  CHECK_THAT(problem(Command::Mark, "C1 \xc2\x85").value_or(""),
             Catch::Contains("control character (code 133)"));
  CHECK_THAT(problem(Command::Mark, "bad \xc3").value_or(""), Catch::Contains("not valid UTF-8"));
  CHECK_THAT(problem(Command::Mark, "overlong \xc0\xaf").value_or(""),
             Catch::Contains("not valid UTF-8"));
  CHECK_THAT(problem(Command::Mark, "surrogate \xed\xa0\x80").value_or(""),
             Catch::Contains("not valid UTF-8"));
  CHECK_THAT(problem(Command::Start, "why").value_or(""), Catch::Contains("START takes no label"));
  CHECK_THAT(problem(Command::Status, "x").value_or(""), Catch::Contains("STATUS takes no label"));
}

TEST_CASE("a raw frame set round-trips pixel for pixel, and a short image is refused") {
  pipescan::FrameSet frame;
  frame.index = 40;
  frame.timestampNs = 1'333'333'320;
  frame.encoderCounts = -17;
  frame.left = cv::Mat(6, 8, CV_8UC1);
  frame.right = cv::Mat(6, 8, CV_8UC1);
  frame.rgb = cv::Mat(3, 4, CV_8UC3);
  cv::randu(frame.left, 0, 256);
  cv::randu(frame.right, 0, 256);
  cv::randu(frame.rgb, 0, 256);
  pipescan::wire::RawFrameEncoder encoder;
  const std::string payload = encoder.encode(frame, 99);
  pipescan::FrameSet decoded;
  std::uint64_t session = 0;
  pipescan::wire::decodeRawFrameSet(payload, decoded, session);
  CHECK(session == 99);
  CHECK(decoded.index == 40);
  CHECK(decoded.timestampNs == frame.timestampNs);
  CHECK(decoded.encoderCounts == -17);
  CHECK(cv::norm(decoded.left, frame.left, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(decoded.right, frame.right, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(decoded.rgb, frame.rgb, cv::NORM_INF) == 0.0);

  // The colour camera's own exposure time comes back; one equal to the frame set's is sent as 0.
  CHECK(decoded.rgbTimestampNs == frame.timestampNs);
  frame.rgbTimestampNs = frame.timestampNs - 16'000'000;
  pipescan::wire::decodeRawFrameSet(encoder.encode(frame, 99), decoded, session);
  CHECK(decoded.rgbTimestampNs == frame.rgbTimestampNs);
  {
    pipescan::wire::RawFrameSet sent;
    REQUIRE(sent.ParseFromString(encoder.encode(frame, 99)));
    CHECK(sent.rgb_timestamp_ns() == frame.rgbTimestampNs);
    sent.set_rgb_timestamp_ns(frame.timestampNs + 11'000'000'000);  // 11 s: not this set's
    CHECK_THROWS_WITH(pipescan::wire::decodeRawFrameSet(sent.SerializeAsString(), decoded, session),
                      Catch::Contains("rgb_timestamp_ns"));
  }
  frame.rgbTimestampNs = frame.timestampNs + 20'000'000'000;
  CHECK_THROWS_WITH(encoder.encode(frame, 99), Catch::Contains("more than 10 s"));
  frame.rgbTimestampNs = 0;

  // No colour image: none comes back.
  frame.rgb.release();
  pipescan::wire::decodeRawFrameSet(encoder.encode(frame, 1), decoded, session);
  CHECK(decoded.rgb.empty());

  // A left image cut short does not decode into a wrong image.
  pipescan::wire::RawFrameSet message;
  REQUIRE(message.ParseFromString(encoder.encode(frame, 1)));
  message.mutable_left()->resize(10);
  CHECK_THROWS_WITH(
      pipescan::wire::decodeRawFrameSet(message.SerializeAsString(), decoded, session),
      Catch::Contains("left image has 10 bytes for 8x6 pixels"));
}
