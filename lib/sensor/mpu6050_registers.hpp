// MPU-6000/MPU-6050 register map, named exactly as in InvenSense's "MPU-6000 and MPU-6050
// Register Map and Descriptions", revision 4.2 (RM-MPU-6000A-00). Data only: addresses, bit
// fields, reset values and the layouts of the burst reads the driver does.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace accelcal::sensor::mpu6050 {

// 7-bit I2C address: AD0 pin low / high.
inline constexpr std::uint8_t kAddressAd0Low = 0x68;
inline constexpr std::uint8_t kAddressAd0High = 0x69;

enum Register : std::uint8_t {
  SELF_TEST_X = 0x0D,
  SELF_TEST_Y = 0x0E,
  SELF_TEST_Z = 0x0F,
  SELF_TEST_A = 0x10,
  SMPLRT_DIV = 0x19,
  CONFIG = 0x1A,
  GYRO_CONFIG = 0x1B,
  ACCEL_CONFIG = 0x1C,
  FIFO_EN = 0x23,
  I2C_MST_CTRL = 0x24,
  I2C_MST_STATUS = 0x36,
  INT_PIN_CFG = 0x37,
  INT_ENABLE = 0x38,
  INT_STATUS = 0x3A,
  ACCEL_XOUT_H = 0x3B,
  ACCEL_XOUT_L = 0x3C,
  ACCEL_YOUT_H = 0x3D,
  ACCEL_YOUT_L = 0x3E,
  ACCEL_ZOUT_H = 0x3F,
  ACCEL_ZOUT_L = 0x40,
  TEMP_OUT_H = 0x41,
  TEMP_OUT_L = 0x42,
  GYRO_XOUT_H = 0x43,
  GYRO_XOUT_L = 0x44,
  GYRO_YOUT_H = 0x45,
  GYRO_YOUT_L = 0x46,
  GYRO_ZOUT_H = 0x47,
  GYRO_ZOUT_L = 0x48,
  EXT_SENS_DATA_00 = 0x49,
  I2C_MST_DELAY_CTRL = 0x67,
  SIGNAL_PATH_RESET = 0x68,
  USER_CTRL = 0x6A,
  PWR_MGMT_1 = 0x6B,
  PWR_MGMT_2 = 0x6C,
  FIFO_COUNTH = 0x72,
  FIFO_COUNTL = 0x73,
  FIFO_R_W = 0x74,
  WHO_AM_I = 0x75,
};

inline constexpr std::size_t kRegisterCount = 0x76;  // 0x00 .. WHO_AM_I

// Reset values (section 3): every register is 0x00 except these two.
inline constexpr std::uint8_t kPwrMgmt1Reset = 0x40;  // SLEEP
inline constexpr std::uint8_t kWhoAmIValue = 0x68;    // bits [6:1] = 0b110100, AD0 not included

// CONFIG (0x1A)
namespace config {
inline constexpr std::uint8_t EXT_SYNC_SET_MASK = 0x38;  // [5:3]
inline constexpr std::uint8_t DLPF_CFG_MASK = 0x07;      // [2:0]
}  // namespace config

// GYRO_CONFIG (0x1B)
namespace gyro_config {
inline constexpr std::uint8_t XG_ST = 1u << 7;
inline constexpr std::uint8_t YG_ST = 1u << 6;
inline constexpr std::uint8_t ZG_ST = 1u << 5;
inline constexpr std::uint8_t FS_SEL_MASK = 0x18;  // [4:3]
inline constexpr unsigned FS_SEL_SHIFT = 3;
}  // namespace gyro_config

// ACCEL_CONFIG (0x1C)
namespace accel_config {
inline constexpr std::uint8_t XA_ST = 1u << 7;
inline constexpr std::uint8_t YA_ST = 1u << 6;
inline constexpr std::uint8_t ZA_ST = 1u << 5;
inline constexpr std::uint8_t AFS_SEL_MASK = 0x18;  // [4:3]
inline constexpr unsigned AFS_SEL_SHIFT = 3;
}  // namespace accel_config

// FIFO_EN (0x23): what goes into the FIFO, written in register order (accel, temp, gyro).
namespace fifo_en {
inline constexpr std::uint8_t TEMP_FIFO_EN = 1u << 7;
inline constexpr std::uint8_t XG_FIFO_EN = 1u << 6;
inline constexpr std::uint8_t YG_FIFO_EN = 1u << 5;
inline constexpr std::uint8_t ZG_FIFO_EN = 1u << 4;
inline constexpr std::uint8_t ACCEL_FIFO_EN = 1u << 3;
inline constexpr std::uint8_t SLV2_FIFO_EN = 1u << 2;
inline constexpr std::uint8_t SLV1_FIFO_EN = 1u << 1;
inline constexpr std::uint8_t SLV0_FIFO_EN = 1u << 0;
}  // namespace fifo_en

// INT_PIN_CFG (0x37)
namespace int_pin_cfg {
inline constexpr std::uint8_t INT_LEVEL = 1u << 7;
inline constexpr std::uint8_t INT_OPEN = 1u << 6;
inline constexpr std::uint8_t LATCH_INT_EN = 1u << 5;
inline constexpr std::uint8_t INT_RD_CLEAR = 1u << 4;
inline constexpr std::uint8_t FSYNC_INT_LEVEL = 1u << 3;
inline constexpr std::uint8_t FSYNC_INT_EN = 1u << 2;
inline constexpr std::uint8_t I2C_BYPASS_EN = 1u << 1;
}  // namespace int_pin_cfg

// INT_ENABLE (0x38) and INT_STATUS (0x3A) share bit positions.
namespace int_enable {
inline constexpr std::uint8_t FIFO_OFLOW_EN = 1u << 4;
inline constexpr std::uint8_t I2C_MST_INT_EN = 1u << 3;
inline constexpr std::uint8_t DATA_RDY_EN = 1u << 0;
}  // namespace int_enable
namespace int_status {
inline constexpr std::uint8_t FIFO_OFLOW_INT = 1u << 4;
inline constexpr std::uint8_t I2C_MST_INT = 1u << 3;
inline constexpr std::uint8_t DATA_RDY_INT = 1u << 0;
}  // namespace int_status

// SIGNAL_PATH_RESET (0x68)
namespace signal_path_reset {
inline constexpr std::uint8_t GYRO_RESET = 1u << 2;
inline constexpr std::uint8_t ACCEL_RESET = 1u << 1;
inline constexpr std::uint8_t TEMP_RESET = 1u << 0;
}  // namespace signal_path_reset

// USER_CTRL (0x6A)
namespace user_ctrl {
inline constexpr std::uint8_t FIFO_EN = 1u << 6;
inline constexpr std::uint8_t I2C_MST_EN = 1u << 5;
inline constexpr std::uint8_t I2C_IF_DIS = 1u << 4;  // MPU-6000 only (SPI); write 0 on MPU-6050
inline constexpr std::uint8_t FIFO_RESET = 1u << 2;
inline constexpr std::uint8_t I2C_MST_RESET = 1u << 1;
inline constexpr std::uint8_t SIG_COND_RESET = 1u << 0;
}  // namespace user_ctrl

// PWR_MGMT_1 (0x6B)
namespace pwr_mgmt_1 {
inline constexpr std::uint8_t DEVICE_RESET = 1u << 7;
inline constexpr std::uint8_t SLEEP = 1u << 6;
inline constexpr std::uint8_t CYCLE = 1u << 5;
inline constexpr std::uint8_t TEMP_DIS = 1u << 3;
inline constexpr std::uint8_t CLKSEL_MASK = 0x07;
inline constexpr std::uint8_t CLKSEL_INTERNAL_8MHZ = 0;
inline constexpr std::uint8_t CLKSEL_PLL_XGYRO = 1;  // recommended for stability (section 4.28)
}  // namespace pwr_mgmt_1

// PWR_MGMT_2 (0x6C)
namespace pwr_mgmt_2 {
inline constexpr std::uint8_t LP_WAKE_CTRL_MASK = 0xC0;
inline constexpr std::uint8_t STBY_XA = 1u << 5;
inline constexpr std::uint8_t STBY_YA = 1u << 4;
inline constexpr std::uint8_t STBY_ZA = 1u << 3;
inline constexpr std::uint8_t STBY_XG = 1u << 2;
inline constexpr std::uint8_t STBY_YG = 1u << 1;
inline constexpr std::uint8_t STBY_ZG = 1u << 0;
}  // namespace pwr_mgmt_2

inline constexpr std::size_t kFifoSizeBytes = 1024;

// Gyroscope output rate, the base the sample rate divides (SMPLRT_DIV section 4.2):
// 8 kHz with the DLPF off (DLPF_CFG 0 or 7), 1 kHz with it on.
inline constexpr int kGyroOutputRateDlpfOffHz = 8000;
inline constexpr int kGyroOutputRateDlpfOnHz = 1000;

// Temperature in degrees C = TEMP_OUT / 340 + 36.53 (section 4.18).
inline constexpr double kTempCountsPerC = 340.0;
inline constexpr double kTempOffsetC = 36.53;

// Accelerometer sensitivity per AFS_SEL (0..3 = +-2, 4, 8, 16 g) and gyro per FS_SEL
// (0..3 = +-250, 500, 1000, 2000 deg/s), section 4.17 and 4.19.
inline constexpr std::array<int, 4> kAccelRangesG{2, 4, 8, 16};
inline constexpr std::array<double, 4> kAccelCountsPerG{16384.0, 8192.0, 4096.0, 2048.0};
inline constexpr std::array<int, 4> kGyroRangesDps{250, 500, 1000, 2000};
inline constexpr std::array<double, 4> kGyroCountsPerDps{131.0, 65.5, 32.8, 16.4};

// The 14-byte burst from ACCEL_XOUT_H: big-endian int16 each, in register order.
struct SensorDataBurst {
  std::array<std::uint8_t, 6> accel;  // ACCEL_XOUT_H .. ACCEL_ZOUT_L
  std::array<std::uint8_t, 2> temp;   // TEMP_OUT_H, TEMP_OUT_L
  std::array<std::uint8_t, 6> gyro;   // GYRO_XOUT_H .. GYRO_ZOUT_L
};
static_assert(sizeof(SensorDataBurst) == GYRO_ZOUT_L - ACCEL_XOUT_H + 1);
static_assert(sizeof(SensorDataBurst) == 14);

// The register-mode read: INT_STATUS and the data burst in one block transfer (0x3A..0x48), so
// the data-ready flag and the data it announces arrive together.
struct StatusAndDataBurst {
  std::uint8_t int_status;
  SensorDataBurst data;
};
static_assert(sizeof(StatusAndDataBurst) == GYRO_ZOUT_L - INT_STATUS + 1);
static_assert(sizeof(StatusAndDataBurst) <= 32, "must fit one SMBus I2C-block read");

// FIFO frames as the driver configures them (FIFO_EN): accel + temp, or accel + temp + gyro.
struct FifoFrameAccelTemp {
  std::array<std::uint8_t, 6> accel;
  std::array<std::uint8_t, 2> temp;
};
static_assert(sizeof(FifoFrameAccelTemp) == 8);
using FifoFrameAccelTempGyro = SensorDataBurst;
static_assert(sizeof(FifoFrameAccelTempGyro) == 14);

// FIFO_COUNTH/L: big-endian byte count.
struct FifoCountBurst {
  std::uint8_t count_h;
  std::uint8_t count_l;
};
static_assert(sizeof(FifoCountBurst) == FIFO_COUNTL - FIFO_COUNTH + 1);

}  // namespace accelcal::sensor::mpu6050
