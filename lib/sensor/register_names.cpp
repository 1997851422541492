#include "sensor/register_names.hpp"

#include <array>
#include <utility>

#include "sensor/mpu6050_registers.hpp"

namespace accelcal::sensor::mpu6050 {

namespace {
constexpr std::array<std::pair<std::uint8_t, const char*>, 38> kNames{{
    {SELF_TEST_X, "SELF_TEST_X"},
    {SELF_TEST_Y, "SELF_TEST_Y"},
    {SELF_TEST_Z, "SELF_TEST_Z"},
    {SELF_TEST_A, "SELF_TEST_A"},
    {SMPLRT_DIV, "SMPLRT_DIV"},
    {CONFIG, "CONFIG"},
    {GYRO_CONFIG, "GYRO_CONFIG"},
    {ACCEL_CONFIG, "ACCEL_CONFIG"},
    {FIFO_EN, "FIFO_EN"},
    {I2C_MST_CTRL, "I2C_MST_CTRL"},
    {I2C_MST_STATUS, "I2C_MST_STATUS"},
    {INT_PIN_CFG, "INT_PIN_CFG"},
    {INT_ENABLE, "INT_ENABLE"},
    {INT_STATUS, "INT_STATUS"},
    {ACCEL_XOUT_H, "ACCEL_XOUT_H"},
    {ACCEL_XOUT_L, "ACCEL_XOUT_L"},
    {ACCEL_YOUT_H, "ACCEL_YOUT_H"},
    {ACCEL_YOUT_L, "ACCEL_YOUT_L"},
    {ACCEL_ZOUT_H, "ACCEL_ZOUT_H"},
    {ACCEL_ZOUT_L, "ACCEL_ZOUT_L"},
    {TEMP_OUT_H, "TEMP_OUT_H"},
    {TEMP_OUT_L, "TEMP_OUT_L"},
    {GYRO_XOUT_H, "GYRO_XOUT_H"},
    {GYRO_XOUT_L, "GYRO_XOUT_L"},
    {GYRO_YOUT_H, "GYRO_YOUT_H"},
    {GYRO_YOUT_L, "GYRO_YOUT_L"},
    {GYRO_ZOUT_H, "GYRO_ZOUT_H"},
    {GYRO_ZOUT_L, "GYRO_ZOUT_L"},
    {EXT_SENS_DATA_00, "EXT_SENS_DATA_00"},
    {I2C_MST_DELAY_CTRL, "I2C_MST_DELAY_CTRL"},
    {SIGNAL_PATH_RESET, "SIGNAL_PATH_RESET"},
    {USER_CTRL, "USER_CTRL"},
    {PWR_MGMT_1, "PWR_MGMT_1"},
    {PWR_MGMT_2, "PWR_MGMT_2"},
    {FIFO_COUNTH, "FIFO_COUNTH"},
    {FIFO_COUNTL, "FIFO_COUNTL"},
    {FIFO_R_W, "FIFO_R_W"},
    {WHO_AM_I, "WHO_AM_I"},
}};
}  // namespace

std::string register_name(std::uint8_t reg) {
  for (const auto& [address, name] : kNames) {
    if (address == reg)
      return name;
  }
  return {};
}

}  // namespace accelcal::sensor::mpu6050
