#include "pipescan/daemon/options_from_config.h"

#include <cstdint>
#include <string>

#include "pipescan/common/input_error.h"
#include "pipescan/hardware/hardware_frame_source.h"
#include "pipescan/io/rig_file.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/source/replay_source.h"
#include "pipescan/source/sim_source.h"

namespace pipescan::daemon {

namespace {

hardware::V4l2CameraSettings cameraSettings(const config::CameraConfig& camera) {
  hardware::V4l2CameraSettings settings;
  settings.device = camera.device;
  settings.format = camera.format;
  settings.width = camera.width;
  settings.height = camera.height;
  settings.fps = camera.fps;
  settings.buffers = camera.buffers;
  settings.exposureUs = camera.exposureUs;
  settings.gain = camera.gain;
  settings.controls = camera.controls;
  return settings;
}

pipeline::ThreadPlacement placement(const config::ThreadConfig& thread) {
  pipeline::ThreadPlacement placement;
  placement.cpu = thread.cpu;
  placement.policy = thread.policy == config::SchedPolicy::Fifo ? pipeline::SchedPolicy::Fifo
                                                                : pipeline::SchedPolicy::Other;
  placement.priority = thread.priority;
  return placement;
}

}  // namespace

profile::ScanCoreOptions scanCoreOptions(const config::DaemonConfig& config) {
  profile::ScanCoreOptions options;
  options.rayCount = config.scan.rays;
  options.planeSource = config.scan.plane;
  return options;
}

pipeline::PipelineOptions pipelineOptions(const config::DaemonConfig& config) {
  pipeline::PipelineOptions options;
  options.scan = scanCoreOptions(config);
  options.pipeline.framePool = config.pipeline.framePool;
  options.pipeline.ringPool = config.pipeline.ringPool;
  options.pipeline.queueDepth = config.pipeline.queueDepth;
  options.pipeline.drop = config.pipeline.drop == config::DropPolicy::DropNewest
                              ? pipeline::DropPolicy::DropNewest
                              : pipeline::DropPolicy::DropOldest;
  options.pipeline.stereoWorkers = config.pipeline.stereoWorkers;
  options.threads.capture = placement(config.threads.capture);
  options.threads.stereo = placement(config.threads.stereo);
  options.threads.stereoWorker = placement(config.threads.stereoWorker);
  options.threads.fusion = placement(config.threads.fusion);
  options.threads.publish = placement(config.threads.publish);
  options.startMeasuring = config.service.startScanning;
  options.rawEveryNth = config.recorder.enabled ? config.recorder.rawEveryNth : 0;
  return options;
}

record::RecorderOptions recorderOptions(const config::DaemonConfig& config) {
  record::RecorderOptions options;
  options.enabled = config.recorder.enabled;
  options.directory = config.recorder.directory;
  options.rotateBytes = static_cast<std::uint64_t>(config.recorder.rotateMb * 1024.0 * 1024.0);
  options.rotateAgeNs = static_cast<std::uint64_t>(config.recorder.rotateMinutes * 60e9);
  options.minFreeBytes = static_cast<std::uint64_t>(config.recorder.minFreeMb * 1024.0 * 1024.0);
  return options;
}

hardware::CameraSettingNamer cameraSettingNamer() {
  return [](const std::string& role, const std::string& setting) {
    const std::string table = role.empty() ? "[cameras]" : "[cameras." + role + "]";
    return setting.empty() ? table : table + " " + setting;
  };
}

hardware::V4l2FrameSourceOptions cameraSourceOptions(const config::CamerasConfig& cameras) {
  hardware::V4l2FrameSourceOptions options;
  options.layout = cameras.layout == config::CamerasConfig::Layout::SideBySide
                       ? hardware::CameraLayout::SideBySide
                       : hardware::CameraLayout::Separate;
  options.left = cameraSettings(cameras.left);
  options.right = cameraSettings(cameras.right);
  options.stereo = cameraSettings(cameras.stereo);
  options.colour = cameraSettings(cameras.colour);
  options.pairToleranceMs = cameras.pairToleranceMs;
  options.colourSync = cameras.colourSync == config::CamerasConfig::ColourSync::Latest
                           ? hardware::ColourSync::Latest
                           : hardware::ColourSync::Paired;
  options.y16ShiftBits = cameras.y16ShiftBits;
  options.nameSetting = cameraSettingNamer();
  return options;
}

hardware::EncoderReaderOptions encoderOptions(const config::EncoderConfig& encoder) {
  hardware::EncoderReaderOptions options;
  options.chip = encoder.chip;
  options.lineA = encoder.lineA;
  options.lineB = encoder.lineB;
  options.reverse = encoder.reverse;
  options.nameSetting = [](const std::string& setting) {
    return "[encoder] " + (setting == "lines" ? std::string("line_a, line_b") : setting);
  };
  return options;
}

hardware::ButtonOptions buttonOptions(const config::ButtonConfig& button) {
  hardware::ButtonOptions options;
  options.chip = button.chip;
  options.line = button.line;
  options.activeLow = button.activeLow;
  options.debounceMs = button.debounceMs;
  options.longPressMs = button.longPressMs;
  options.unit = button.unit;
  options.nameSetting = [](const std::string& setting) { return "[button] " + setting; };
  return options;
}

std::unique_ptr<source::FrameSource> makeFrameSource(const config::DaemonConfig& config) {
  switch (config.source) {
    case config::SourceKind::Sim: {
      sim::ScenarioParams params = sim::makeScenario(config.sim.scenario);
      if (!config.sim.overrides.empty()) sim::applyScenarioFile(params, config.sim.overrides);
      params.seed = config.sim.seed;
      params.fps = config.sim.fps;
      if (config.sim.frames > 0) params.frameCount = config.sim.frames;
      source::SimSourceOptions options;
      options.paced = config.sim.paced;
      options.frames = params.frameCount;
      options.prerender = config.sim.prerender;
      options.renderThreads = config.sim.renderThreads;
      return std::make_unique<source::SimFrameSource>(params, options);
    }
    case config::SourceKind::Replay: {
      source::ReplaySourceOptions options;
      options.realTime = config.replay.realtime;
      options.loop = config.replay.loop;
      return std::make_unique<source::ReplayFrameSource>(config.replay.run, options);
    }
    case config::SourceKind::V4l2:
      return hardware::makeHardwareFrameSource(cameraSourceOptions(config.cameras),
                                               encoderOptions(config.encoder),
                                               io::loadRig(config.scan.rigFile));
  }
  throw InputError(config.file.string() + ": unknown source.kind");
}

}  // namespace pipescan::daemon
