// The noise model file: the shipped default equals the paper's values, every key is read,
// and each kind of bad input is one InputError naming the file and the key.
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
      "needle_slip: {translation: 0.0005, rotation: 0.02}\n"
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
  expectError("stentsew: sim-noise/1\ncamera: {latency: [0.1\n", "line");    // YAML syntax
  EXPECT_THROW(readSimNoise("/nonexistent/noise.yaml"), InputError);
}

}  // namespace
}  // namespace stentsew::sim
