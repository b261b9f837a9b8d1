#include <catch2/catch.hpp>

#include "config_test_text.h"
#include "pipescan/common/input_error.h"
#include "pipescan/config/daemon_config.h"
#include "support/temp_dir.h"

namespace pipescan::config {
namespace {

using testing::configError;

TEST_CASE("a syntax error names the file, line and column and toml++'s description", "[config]") {
  CHECK(configError("[pipeline]\nqueue_depth = 4\nframe_pool = = 3\n") ==
        "test.toml:3:14: TOML syntax error: Error while parsing value: could not determine "
        "value type");
  CHECK(configError("[pipeline\n") ==
        "test.toml:1:10: TOML syntax error: Error while parsing table header: expected ']', "
        "saw '\\n'");
}

TEST_CASE("an unknown key names the full key and the closest known one", "[config]") {
  CHECK(configError("[pipeline]\nqueue_dept = 4\n") ==
        "test.toml:2:1: unknown key 'pipeline.queue_dept' (did you mean 'queue_depth'?)");
  CHECK(configError("[cameras.left]\nexposure = 4\n") ==
        "test.toml:2:1: unknown key 'cameras.left.exposure' (did you mean 'exposure_us'?)");
  CHECK(configError("\n\nrecorder_dir = \"x\"\n") ==
        "test.toml:3:1: unknown key 'recorder_dir' (did you mean 'recorder'?)");
}

TEST_CASE("a bad log level names the key, the valid levels and the value", "[config]") {
  CHECK(configError("[log]\nlevel = \"verbose\"\n") ==
        "test.toml:2:9: log.level must be one of \"error\", \"warning\", \"notice\", \"info\", "
        "\"debug\", got \"verbose\"");
  CHECK(configError("[log.categories]\ntether = \"DEBUG\"\n") ==
        "test.toml:2:10: log.categories.tether must be one of \"error\", \"warning\", \"notice\", "
        "\"info\", \"debug\", got \"DEBUG\"");
  CHECK(configError("[log]\nlevel = 7\n") ==
        "test.toml:2:9: log.level must be one of \"error\", \"warning\", \"notice\", \"info\", "
        "\"debug\", got 7");
  CHECK(configError("", {"log.categories.record=\"loud\""}) ==
        "--set log.categories.record=\"loud\": log.categories.record must be one of \"error\", "
        "\"warning\", \"notice\", \"info\", \"debug\", got \"loud\"");
}

TEST_CASE("an unknown log category is named with the closest one", "[config]") {
  CHECK(configError("[log.categories]\ntethr = \"debug\"\n") ==
        "test.toml:2:1: unknown key 'log.categories.tethr' (did you mean 'tether'?)");
  CHECK(configError("[log]\ncategory = \"debug\"\n") ==
        "test.toml:2:1: unknown key 'log.category' (did you mean 'categories'?)");
}

TEST_CASE("an unknown table is named as a table", "[config]") {
  CHECK(configError("[pipelin]\nqueue_depth = 4\n") ==
        "test.toml:1:2: unknown table 'pipelin' (did you mean 'pipeline'?)");
  CHECK(configError("[threads.captur]\ncpu = 1\n") ==
        "test.toml:1:10: unknown table 'threads.captur' (did you mean 'capture'?)");
}

TEST_CASE("a wrong type says what was expected and what was found", "[config]") {
  CHECK(configError("[pipeline]\nqueue_depth = \"4\"\n") ==
        "test.toml:2:15: pipeline.queue_depth must be an integer, got a string");
  CHECK(configError("[pipeline]\nqueue_depth = 4.0\n") ==
        "test.toml:2:15: pipeline.queue_depth must be an integer, got a float");
  CHECK(configError("[source.sim]\nfps = \"fast\"\n") ==
        "test.toml:2:7: source.sim.fps must be a number, got a string");
  CHECK(configError("[source.sim]\npaced = 1\n") ==
        "test.toml:2:9: source.sim.paced must be true or false, got 1");
  CHECK(configError("[cameras.left]\ndevice = 0\n") ==
        "test.toml:2:10: cameras.left.device must be a string (in quotes), got an integer");
  CHECK(configError("pipeline = 3\n") ==
        "test.toml:1:12: pipeline must be a table ([pipeline]), got an integer");
  CHECK(configError("[cameras.left]\ncontrols = 3\n") ==
        "test.toml:2:12: cameras.left.controls must be a table of name = integer "
        "({ \"Brightness\" = 0 }), got an integer");
  CHECK(configError("[cameras.left.controls]\nBrightness = \"high\"\n") ==
        "test.toml:2:14: cameras.left.controls.Brightness must be an integer, got a string");
}

TEST_CASE("integers and floats out of range name the range and the value", "[config]") {
  CHECK(configError("[pipeline]\nqueue_depth = 0\n") ==
        "test.toml:2:15: pipeline.queue_depth must be 1..128, got 0");
  CHECK(configError("[pipeline]\nqueue_depth = 129\n") ==
        "test.toml:2:15: pipeline.queue_depth must be 1..128, got 129");
  CHECK(configError("[scan]\nrays = 999\n") ==
        "test.toml:2:8: scan.rays must be 1000..12000, got 999");
  CHECK(configError("[threads.fusion]\ncpu = -2\n") ==
        "test.toml:2:7: threads.fusion.cpu must be -1..1023, got -2");
  CHECK(configError("[source.sim]\nseed = -1\n") ==
        "test.toml:2:8: source.sim.seed must be 0..9223372036854775807, got -1");
  CHECK(configError("[tether]\nstatus_hz = 60\n") ==
        "test.toml:2:13: tether.status_hz must be 0.1..50, got 60");
  CHECK(configError("[tether]\nstatus_hz = 0.05\n") ==
        "test.toml:2:13: tether.status_hz must be 0.1..50, got 0.05");
  CHECK(configError("[recorder]\nrotate_mb = nan\n") ==
        "test.toml:2:13: recorder.rotate_mb must be 1..1e+06, got nan");
  // Beyond int: checked before narrowing.
  CHECK(configError("[cameras.right]\nwidth = 4294967297\n") ==
        "test.toml:2:9: cameras.right.width must be 16..8192, got 4294967297");
}

TEST_CASE("a value not in the list names every valid value", "[config]") {
  CHECK(configError("[pipeline]\ndrop = \"drop-all\"\n") ==
        "test.toml:2:8: pipeline.drop must be one of \"drop-oldest\", \"drop-newest\", got "
        "\"drop-all\"");
  CHECK(configError("[source]\nkind = \"camera\"\n") ==
        "test.toml:2:8: source.kind must be one of \"sim\", \"replay\", \"v4l2\", got \"camera\"");
  CHECK(configError("[source]\nkind = 2\n") ==
        "test.toml:2:8: source.kind must be one of \"sim\", \"replay\", \"v4l2\", got 2");
  CHECK(configError("[cameras.colour]\nformat = \"RGB3\"\n") ==
        "test.toml:2:10: cameras.colour.format must be one of \"GREY\", \"Y16\", \"YUYV\", "
        "\"MJPG\", got \"RGB3\"");
  CHECK(configError("[threads.stereo]\npolicy = \"rr\"\n") ==
        "test.toml:2:10: threads.stereo.policy must be one of \"other\", \"fifo\", got \"rr\"");
  CHECK(configError("[scan]\nplane = \"fit\"\n") ==
        "test.toml:2:9: scan.plane must be one of \"rig\", \"estimate\", got \"fit\"");
  CHECK(configError("[cameras]\nlayout = \"stacked\"\n") ==
        "test.toml:2:10: cameras.layout must be one of \"separate\", \"side-by-side\", got "
        "\"stacked\"");
}

TEST_CASE("the sim scenario must be a built-in one", "[config]") {
  CHECK(
      configError("[source.sim]\nscenario = \"defects_30\"\n") ==
      "test.toml:2:12: source.sim.scenario must be one of \"clean_300\", \"defects_300\", "
      "\"tilted_oval_300\", \"corroded_600\", \"harsh_300\", \"real_300\", \"slip_5m\", "
      "\"oblique_oval_300\", \"pits_600\", \"wet_debris_300\", \"shaky_300\", got \"defects_30\"");
}

TEST_CASE("encoder and button lines must not collide", "[config]") {
  CHECK(configError("[encoder]\nline_a = 4\nline_b = 4\n") ==
        "test.toml:3:10: encoder.line_b must differ from encoder.line_a (both 4)");
  CHECK(configError("[button]\nline = 1\n") ==
        "test.toml:2:8: button.line must differ from encoder.line_a and encoder.line_b on the "
        "same chip \"gpiochip0\", got 1");
  // On another chip the same offset is another line.
  CHECK(configError("[button]\nchip = \"gpiochip1\"\nline = 1\n").empty());
}

TEST_CASE("thread priorities follow the policy", "[config]") {
  CHECK(configError("[threads.capture]\npolicy = \"fifo\"\n") ==
        "test.toml:2:10: threads.capture.priority must be 1..99 for policy \"fifo\", got 0");
  CHECK(configError("[threads.publish]\npriority = 10\n") ==
        "test.toml:2:12: threads.publish.priority must be 0 for policy \"other\" (a priority "
        "needs policy = \"fifo\"), got 10");
  CHECK(configError("[threads.stereo_worker]\npolicy = \"fifo\"\npriority = 99\n").empty());
}

TEST_CASE("each source kind needs its inputs", "[config]") {
  CHECK(configError("[source]\nkind = \"replay\"\n") ==
        "test.toml:2:8: source.kind = \"replay\" needs source.replay.run (the RUN directory to "
        "play back)");
  CHECK(configError("[source]\nkind = \"v4l2\"\n[cameras.left]\ndevice = \"/dev/video0\"\n"
                    "[cameras.right]\ndevice = \"/dev/video2\"\n") ==
        "test.toml:2:8: source.kind = \"v4l2\" needs scan.rig (the rig.yaml of the cameras, "
        "docs/calibration.md)");
  CHECK(configError("[source]\nkind = \"v4l2\"\n[scan]\nrig = \"r.yaml\"\n[cameras.left]\n"
                    "device = \"/dev/video0\"\n") ==
        "test.toml:2:8: source.kind = \"v4l2\" needs cameras.right.device (layout \"separate\")");
  CHECK(configError("[source]\nkind = \"v4l2\"\n[scan]\nrig = \"r.yaml\"\n[cameras]\n"
                    "layout = \"side-by-side\"\n") ==
        "test.toml:2:8: source.kind = \"v4l2\" needs cameras.stereo.device (layout "
        "\"side-by-side\")");
  CHECK(configError("[source]\nkind = \"v4l2\"\n[scan]\nrig = \"r.yaml\"\n[cameras]\n"
                    "layout = \"side-by-side\"\n[cameras.stereo]\ndevice = \"/dev/video0\"\n"
                    "width = 1279\n") ==
        "test.toml:9:9: cameras.stereo.width must be even (left half | right half), got 1279");
}

TEST_CASE("tether endpoints must be ZeroMQ endpoints and distinct", "[config]") {
  CHECK(configError("[tether]\nendpoint = \"5560\"\n") ==
        "test.toml:2:12: tether.endpoint must be a ZeroMQ endpoint such as \"tcp://*:5560\" or "
        "\"ipc:///run/pipescan/ring\", got \"5560\"");
  CHECK(configError("[tether]\ncontrol_endpoint = \"tcp://*:5560\"\n") ==
        "test.toml:2:20: tether.control_endpoint must differ from tether.endpoint (both "
        "\"tcp://*:5560\")");
  CHECK(configError("[tether]\nbackfill_endpoint = \"tcp://*:5561\"\n") ==
        "test.toml:2:21: tether.backfill_endpoint must differ from tether.control_endpoint (both "
        "\"tcp://*:5561\")");
  CHECK(configError("[tether]\nbackfill_endpoint = \"tcp://*:99999\"\n") ==
        "test.toml:2:21: tether.backfill_endpoint must have a TCP port 1..65535 (or * for one the "
        "system picks), got \"99999\" in \"tcp://*:99999\"");
}

TEST_CASE("a tcp endpoint needs an interface and a port 1..65535 or *", "[config]") {
  // ZeroMQ would keep the port's low 16 bits: tcp://*:99999 would listen on 34463.
  CHECK(configError("[tether]\nendpoint = \"tcp://*:99999\"\n") ==
        "test.toml:2:12: tether.endpoint must have a TCP port 1..65535 (or * for one the system "
        "picks), got \"99999\" in \"tcp://*:99999\"");
  CHECK(configError("[tether]\ncontrol_endpoint = \"tcp://127.0.0.1:0\"\n") ==
        "test.toml:2:20: tether.control_endpoint must have a TCP port 1..65535 (or * for one the "
        "system picks), got \"0\" in \"tcp://127.0.0.1:0\"");
  CHECK_THAT(configError("[tether]\nendpoint = \"tcp://*:65536\"\n"),
             Catch::Contains("got \"65536\""));
  CHECK_THAT(configError("[tether]\nendpoint = \"tcp://*:-1\"\n"), Catch::Contains("got \"-1\""));
  CHECK_THAT(configError("[tether]\nendpoint = \"tcp://*:55a0\"\n"),
             Catch::Contains("got \"55a0\""));
  CHECK_THAT(configError("[tether]\nendpoint = \"tcp://*:\"\n"), Catch::Contains("got \"\" in"));
  CHECK_THAT(configError("[tether]\nendpoint = \"tcp://*:18446744073709551617\"\n"),
             Catch::Contains("TCP port 1..65535"));
  CHECK(configError("[tether]\nendpoint = \"tcp://:5560\"\n") ==
        "test.toml:2:12: tether.endpoint must name the interface before :PORT (\"tcp://*:5560\" "
        "for every interface, \"tcp://127.0.0.1:5560\" for this machine only), got "
        "\"tcp://:5560\"");
  CHECK(configError("[tether]\nendpoint = \"tcp://localhost\"\n") ==
        "test.toml:2:12: tether.endpoint must end in :PORT after the interface (\"tcp://*:5560\"), "
        "got \"tcp://localhost\"");
  // An override names itself, like every other key.
  CHECK(configError("", {"tether.control_endpoint=\"tcp://*:70000\""}) ==
        "--set tether.control_endpoint=\"tcp://*:70000\": tether.control_endpoint must have a "
        "TCP port 1..65535 (or * for one the system picks), got \"70000\" in \"tcp://*:70000\"");

  // The edges and the forms ZeroMQ binds.
  for (const char* good :
       {"tcp://*:1", "tcp://*:65535", "tcp://127.0.0.1:*", "tcp://[::1]:5560", "tcp://eth0:5560"}) {
    INFO(good);
    CHECK(configError(std::string("[tether]\nendpoint = \"") + good + "\"\n").empty());
  }
}

TEST_CASE("an ipc endpoint needs a socket path that fits a Unix socket address", "[config]") {
  CHECK(configError("[tether]\nendpoint = \"ipc://\"\n") ==
        "test.toml:2:12: tether.endpoint must name a socket file after \"ipc://\" (e.g. "
        "\"ipc:///run/pipescan/ring\"), got \"ipc://\"");
  const std::string longest = "/" + std::string(106, 'p');
  CHECK(configError("[tether]\nendpoint = \"ipc://" + longest + "\"\n").empty());
  CHECK_THAT(configError("[tether]\ncontrol_endpoint = \"ipc://" + longest + "q\"\n"),
             Catch::StartsWith("test.toml:2:20: tether.control_endpoint must have an ipc path of "
                               "at most 107 bytes (a Unix socket address holds no more), got 108 "
                               "bytes in \"ipc:///ppp"));
}

TEST_CASE("an endpoint of another transport is refused", "[config]") {
  CHECK(configError("[tether]\nendpoint = \"tpc://*:5560\"\n") ==
        "test.toml:2:12: tether.endpoint must use the transport tcp:// (the tether) or ipc:// "
        "(this machine), got \"tpc://*:5560\"");
  CHECK_THAT(configError("[tether]\ncontrol_endpoint = \"inproc://control\"\n"),
             Catch::Contains("tether.control_endpoint must use the transport tcp://"));
}

TEST_CASE("an enabled recorder needs a directory", "[config]") {
  CHECK(configError("[recorder]\ndirectory = \"\"\n") ==
        "test.toml:2:13: recorder.directory must be set when recorder.enabled = true, got \"\"");
  CHECK(configError("[recorder]\nenabled = false\ndirectory = \"\"\n").empty());
}

TEST_CASE("a missing file is named with what to do", "[config]") {
  try {
    loadDaemonConfig("/nonexistent/pipescand.toml");
    FAIL("no error");
  } catch (const InputError& error) {
    CHECK_THAT(error.what(), Catch::StartsWith("/nonexistent/pipescand.toml: cannot read the "
                                               "config file (No such file or directory)"));
  }
}

TEST_CASE("a directory given as the config file is refused by name", "[config]") {
  const pipescan::testing::TempDir directory("pipescan-config-dir");
  try {
    loadDaemonConfig(directory.path());
    FAIL("a directory was read as an empty config");
  } catch (const InputError& error) {
    CHECK_THAT(error.what(), Catch::StartsWith(directory.path().string() +
                                               ": is a directory, expected a TOML file"));
  }
}

TEST_CASE("the frame pool must cover the queue and the sets in flight", "[config]") {
  CHECK(configError("[pipeline]\nqueue_depth = 8\nframe_pool = 12\n") ==
        "test.toml:3:14: pipeline.frame_pool must be at least pipeline.queue_depth + 5 = 13 (the "
        "sets in flight besides the queue), got 12");
}

}  // namespace
}  // namespace pipescan::config
