// The noise model file: the shipped default equals the paper's values, every key is read,
// and each kind of bad input is one InputError naming the file and the key. The same for
// the fault file (sim-faults/1).
#include "sim/io.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "geom/error.hpp"

namespace stentsew::sim {
namespace {

TEST(SimNoiseIo, ShippedDefaultIsThePapersHardware) {
  const SimNoise n = readSimNoise(std::string(STENTSEW_SOURCE_DIR) + "/share/sim/noise.yaml");
  EXPECT_DOUBLE_EQ(n.registration_position, 0.002);
  EXPECT_NEAR(n.registration_rotation, M_PI / 180, 1e-7);
  EXPECT_DOUBLE_EQ(n.arm_repeatability, 0.0001);
  EXPECT_DOUBLE_EQ(n.camera_latency, 0.05);
  EXPECT_DOUBLE_EQ(n.image_noise_sigma, 2.0);
  EXPECT_DOUBLE_EQ(n.image_blur_sigma, 0.7);
  EXPECT_DOUBLE_EQ(n.slip_translation, 0.001);
  EXPECT_NEAR(n.slip_rotation, 5 * M_PI / 180, 1e-7);
  EXPECT_FALSE(n.slip_at_capture);
  EXPECT_DOUBLE_EQ(n.fabric_slack, 0.0003);
  EXPECT_DOUBLE_EQ(n.entanglement_rate, 0.03);
  // The struct's defaults are the same model.
  const SimNoise d;
  EXPECT_NEAR(d.registration_rotation, n.registration_rotation, 1e-7);
  EXPECT_EQ(d.force_sigma, n.force_sigma);
  EXPECT_TRUE(std::filesystem::exists(defaultSimNoisePath())) << defaultSimNoisePath();
}

TEST(SimNoiseIo, EveryKeyIsReadAndMissingKeysKeepDefaults) {
  const SimNoise n = parseSimNoise(
      "stentsew: sim-noise/1\n"
      "registration: {position: 0.001, rotation: 0.01}\n"
      "arm: {repeatability: 0.0002, correlation_time: 2}\n"
      "camera: {latency: 0.1, frame_drop_rate: 0.05, image_noise_sigma: 4, blur_sigma: 1.5}\n"
      "needle_slip: {translation: 0.0005, rotation: 0.02, realised: capture}\n"
      "fabric: {slack: 0.0001}\n"
      "thread: {entanglement_rate: 0.1}\n"
      "force_sensor: {force_sigma: 0.1, torque_sigma: 0.01}\n");
  EXPECT_EQ(n.registration_position, 0.001);
  EXPECT_EQ(n.registration_rotation, 0.01);
  EXPECT_EQ(n.arm_repeatability, 0.0002);
  EXPECT_EQ(n.arm_correlation_time, 2);
  EXPECT_EQ(n.camera_latency, 0.1);
  EXPECT_EQ(n.frame_drop_rate, 0.05);
  EXPECT_EQ(n.image_noise_sigma, 4);
  EXPECT_EQ(n.image_blur_sigma, 1.5);
  EXPECT_EQ(n.slip_translation, 0.0005);
  EXPECT_EQ(n.slip_rotation, 0.02);
  EXPECT_TRUE(n.slip_at_capture);
  EXPECT_EQ(n.fabric_slack, 0.0001);
  EXPECT_EQ(n.entanglement_rate, 0.1);
  EXPECT_EQ(n.force_sigma, 0.1);
  EXPECT_EQ(n.torque_sigma, 0.01);
  const SimNoise partial = parseSimNoise("stentsew: sim-noise/1\nfabric: {slack: 0.0002}\n");
  EXPECT_EQ(partial.fabric_slack, 0.0002);
  EXPECT_EQ(partial.entanglement_rate, SimNoise().entanglement_rate);
}

void expectError(const std::string& text, const std::string& where_part) {
  try {
    parseSimNoise(text, "n.yaml");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "n.yaml");
    EXPECT_NE(std::string(e.what()).find(where_part), std::string::npos) << e.what();
  }
}

TEST(SimNoiseIo, BadInputIsOneClearError) {
  expectError("registration: {position: 0.002}\n", "stentsew");                // no header
  expectError("stentsew: plan/1\n", "sim-noise");                            // other kind
  expectError("stentsew: sim-noise/2\n", "newer");                            // newer version
  expectError("stentsew: sim-noise/1\nfabrik: {slack: 0}\n", "fabrik");       // unknown section
  expectError("stentsew: sim-noise/1\nfabric: {slak: 0}\n", "slak");          // unknown key
  expectError("stentsew: sim-noise/1\narm: {repeatability: -1}\n", "arm.repeatability");
  expectError("stentsew: sim-noise/1\nthread: {entanglement_rate: 1.5}\n", "thread.entanglement_rate");
  expectError("stentsew: sim-noise/1\ncamera: {latency: fast}\n", "camera.latency");
  expectError("stentsew: sim-noise/1\ncamera: 3\n", "camera");
  expectError("stentsew: sim-noise/1\nneedle_slip: {realised: later}\n", "needle_slip.realised");
  expectError("stentsew: sim-noise/1\ncamera: {latency: [0.1\n", "line");    // YAML syntax
  EXPECT_THROW(readSimNoise("/nonexistent/noise.yaml"), InputError);
}

TEST(SimFaultsIo, EveryKeyIsReadAndMissingKeysInjectNothing) {
  const SimFaults f = parseSimFaults(
      "stentsew: sim-faults/1\n"
      "arm_unresponsive: {B: [12.0, 14.5], C: [1, 2]}\n"
      "arm_refuse_commands: {A: 3}\n"
      "needle_driver_unresponsive: {B: [20, 21.25]}\n"
      "force_unresponsive: [30, 31]\n"
      "force_spike: {window: [30.2, 30.4], force: [1, -2, 40]}\n"
      "camera_dropout: [5.0, 7.5]\n"
      "occlusions:\n"
      "  - {markers: [0, 1, 2], window: [4, 10]}\n"
      "  - {markers: [20], window: [11, 12]}\n");
  EXPECT_FALSE(f.arm_unresponsive[0].active(13.0));
  EXPECT_EQ(f.arm_unresponsive[1].from, 12.0);
  EXPECT_EQ(f.arm_unresponsive[1].until, 14.5);
  EXPECT_TRUE(f.arm_unresponsive[1].active(12.0));
  EXPECT_FALSE(f.arm_unresponsive[1].active(14.5));  // [from, until)
  EXPECT_EQ(f.arm_unresponsive[2].from, 1.0);
  EXPECT_EQ(f.arm_unresponsive[2].until, 2.0);
  EXPECT_EQ(f.arm_refuse_commands[0], 3);
  EXPECT_EQ(f.arm_refuse_commands[1], 0);
  EXPECT_EQ(f.arm_refuse_commands[2], 0);
  EXPECT_FALSE(f.needle_driver_unresponsive[0].active(20.5));
  EXPECT_EQ(f.needle_driver_unresponsive[1].from, 20.0);
  EXPECT_EQ(f.needle_driver_unresponsive[1].until, 21.25);
  EXPECT_EQ(f.force_unresponsive.from, 30.0);
  EXPECT_EQ(f.force_unresponsive.until, 31.0);
  EXPECT_EQ(f.force_spike.from, 30.2);
  EXPECT_EQ(f.force_spike.until, 30.4);
  EXPECT_EQ(f.spike_force, Eigen::Vector3d(1, -2, 40));
  EXPECT_EQ(f.camera_dropout.from, 5.0);
  EXPECT_EQ(f.camera_dropout.until, 7.5);
  ASSERT_EQ(f.occlusions.size(), 2u);
  EXPECT_EQ(f.occlusions[0].marker_ids, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(f.occlusions[0].window.from, 4.0);
  EXPECT_EQ(f.occlusions[0].window.until, 10.0);
  EXPECT_EQ(f.occlusions[1].marker_ids, (std::vector<int>{20}));
  EXPECT_EQ(f.occlusions[1].window.from, 11.0);

  // Only the header: nothing is ever active; a spike without a force keeps SimFaults' force.
  const SimFaults none = parseSimFaults("stentsew: sim-faults/1\n");
  for (double t : {0.0, 1.0, 1e6}) {
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(none.arm_unresponsive[i].active(t));
    for (int i = 0; i < 2; ++i) EXPECT_FALSE(none.needle_driver_unresponsive[i].active(t));
    EXPECT_FALSE(none.force_unresponsive.active(t));
    EXPECT_FALSE(none.force_spike.active(t));
    EXPECT_FALSE(none.camera_dropout.active(t));
  }
  EXPECT_TRUE(none.occlusions.empty());
  EXPECT_EQ(none.arm_refuse_commands, (std::array<int, 3>{0, 0, 0}));
  const SimFaults spike = parseSimFaults("stentsew: sim-faults/1\nforce_spike: {window: [1, 2]}\n");
  EXPECT_EQ(spike.spike_force, SimFaults().spike_force);
  EXPECT_TRUE(spike.force_spike.active(1.5));
}

void expectFaultsError(const std::string& text, const std::string& where_part) {
  try {
    parseSimFaults(text, "f.yaml");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.yaml");
    EXPECT_NE(std::string(e.what()).find(where_part), std::string::npos) << e.what();
  }
}

TEST(SimFaultsIo, BadInputIsOneClearError) {
  const std::string h = "stentsew: sim-faults/1\n";
  expectFaultsError("camera_dropout: [1, 2]\n", "stentsew");                  // no header
  expectFaultsError("stentsew: sim-noise/1\n", "sim-faults");                 // other kind
  expectFaultsError("stentsew: sim-faults/2\n", "newer");                     // newer version
  expectFaultsError(h + "camera_drop: [1, 2]\n", "camera_drop");              // unknown key
  expectFaultsError(h + "force_spike: {window: [1, 2], torque: [0, 0, 1]}\n", "torque");  // unknown nested key
  expectFaultsError(h + "occlusions: [{markers: [1], window: [1, 2], when: 3}]\n", "when");
  expectFaultsError(h + "camera_dropout: [5, 2]\n", "camera_dropout");         // from > until
  expectFaultsError(h + "camera_dropout: [5, 2]\n", "from < until");
  expectFaultsError(h + "force_unresponsive: [3, 3]\n", "force_unresponsive");  // empty window
  expectFaultsError(h + "camera_dropout: [-1, 2]\n", "camera_dropout");         // before the start
  expectFaultsError(h + "camera_dropout: [1, 2, 3]\n", "camera_dropout");       // not a pair
  expectFaultsError(h + "camera_dropout: [1, soon]\n", "camera_dropout[1]");    // not a number
  expectFaultsError(h + "arm_unresponsive: {D: [1, 2]}\n", "arm_unresponsive.D");  // unknown arm
  expectFaultsError(h + "arm_unresponsive: {D: [1, 2]}\n", "unknown arm 'D'");
  expectFaultsError(h + "needle_driver_unresponsive: {C: [1, 2]}\n", "needle_driver_unresponsive.C");
  expectFaultsError(h + "arm_unresponsive: {B: [2, 1]}\n", "arm_unresponsive.B");  // reversed, per arm
  expectFaultsError(h + "arm_unresponsive: [1, 2]\n", "arm_unresponsive");      // not a map
  expectFaultsError(h + "arm_refuse_commands: {B: -1}\n", "arm_refuse_commands.B");  // negative count
  expectFaultsError(h + "arm_refuse_commands: {B: 1.5}\n", "arm_refuse_commands.B");
  expectFaultsError(h + "force_spike: {force: [0, 0, 50]}\n", "force_spike.window");  // window required
  expectFaultsError(h + "force_spike: {window: [1, 2], force: [0, 50]}\n", "force_spike.force");
  expectFaultsError(h + "occlusions: [{markers: [-3], window: [1, 2]}]\n", "occlusions[0].markers[0]");
  expectFaultsError(h + "occlusions: [{markers: [], window: [1, 2]}]\n", "occlusions[0].markers");
  expectFaultsError(h + "occlusions: [{markers: [1]}]\n", "occlusions[0].window");
  expectFaultsError(h + "occlusions: {markers: [1], window: [1, 2]}\n", "occlusions");  // not a list
  expectFaultsError(h + "camera_dropout: [1, 2\n", "line");                     // YAML syntax
  EXPECT_THROW(readSimFaults("/nonexistent/faults.yaml"), InputError);
}

}  // namespace
}  // namespace stentsew::sim
