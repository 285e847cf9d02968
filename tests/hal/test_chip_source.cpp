// The chip sources (hal/chip_source.hpp) through the host_sim emulators and their emulated
// data-ready: timing, the watermark, and every fault of issue 7 - FIFO overflow (stuck line),
// chip reset mid-run, EIO on repeated transfers, wrong WHO_AM_I, all-0xFF, bad header,
// invalid sample. Sample k carries k in accel x (chip_rig.hpp): expected losses are counted
// from the samples pushed, independently of the source's own arithmetic.
#include <cerrno>
#include <cstdint>
#include <memory>
#include <string>

#include "chip_rig.hpp"
#include "jumptrack/hal/chip_source.hpp"
#include "jumptrack/core/constants.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using namespace jt::hal::test;

namespace {
int count_kind(const SourceEvent* events, int n, SourceEventKind kind) {
  int c = 0;
  for (int i = 0; i < n; ++i) c += events[i].kind == kind ? 1 : 0;
  return c;
}
const SourceEvent* find_kind(const SourceEvent* events, int n, SourceEventKind kind) {
  for (int i = 0; i < n; ++i) {
    if (events[i].kind == kind) return &events[i];
  }
  return nullptr;
}
}  // namespace

TEST_GROUP(HalIcm42688Source){};

TEST(HalIcm42688Source, EveryTickArrivesAtItsTimeInWatermarkBatches) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  LONGS_EQUAL(0x04, rig->emu.reg(
                        0x65));  // INT_SOURCE0: FIFO threshold to INT1 (docs/hal.md#register-facts)
  LONGS_EQUAL(0x03, rig->emu.reg(0x14));  // INT_CONFIG: push-pull, active high for rising
  STRCMP_EQUAL("ICM-42688-P on /dev/spidev0.0", rig->src->name());
  DOUBLES_EQUAL(1000.0, rig->src->nominal_rate_hz(), 1e-9);
  ImuSample out[128];
  std::int64_t expect = 0;
  for (int r = 0; r < 10; ++r) {
    LONGS_EQUAL(8, rig->read(out));  // one watermark of 8 packets per edge
    for (int i = 0; i < 8; ++i, ++expect) {
      LONGS_EQUAL(expect, sample_index(out[i]));
      LONGS_EQUAL(expect * 1000000, out[i].time_ns);  // back-dated from the edge = truth
      LONGS_EQUAL(0, out[i].flags & kFlagGapBefore);
      DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[i].accel_sensor_mps2[2], 1e-4);
    }
  }
  SourceEvent ev[8];
  LONGS_EQUAL(0, drain_events(*rig->src, ev));
  LONGS_EQUAL(0, rig->src->lost_samples());
}

TEST(HalIcm42688Source, FallingEdgeConfiguresActiveLow) {
  DeviceConfig c = icm_config();
  c.data_ready.edge = EdgeKind::kFalling;
  std::unique_ptr<IcmRig> rig(make_icm_rig(c));
  CHECK_TRUE(rig->src->start().ok());
  LONGS_EQUAL(0x02, rig->emu.reg(0x14));  // push-pull, active low (the default polarity)
}

TEST(HalIcm42688Source, StuckLineTimesOutThenOverflowIsCountedExactly) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));  // samples 0..7
  rig->emu.faults().set_int_stuck(true);
  LONGS_EQUAL(0, rig->read(out));  // 100 ms of emulated time: samples 8..107 wait in the FIFO
  LONGS_EQUAL(0, rig->read(out));  // 108..207: the 2048-byte FIFO holds 128, the rest is lost
  SourceEvent ev[16];
  int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(2, n);
  CHECK_TRUE(ev[0].kind == SourceEventKind::kDataReadyTimeout);
  CHECK_TRUE(ev[1].kind == SourceEventKind::kDataReadyTimeout);
  rig->emu.faults().set_int_stuck(false);
  // Sample 208 finds the FIFO full (lost too) and raises the edge.
  LONGS_EQUAL(128, rig->read(out));
  LONGS_EQUAL(8, sample_index(out[0]));
  LONGS_EQUAL(135, sample_index(out[127]));
  LONGS_EQUAL(135 * 1000000, out[127].time_ns);  // re-dated by the lost-packet count
  n = drain_events(*rig->src, ev);
  const SourceEvent* ovf = find_kind(ev, n, SourceEventKind::kFifoOverflow);
  CHECK_TRUE(ovf != nullptr);
  LONGS_EQUAL(208 - 135, ovf->lost_samples);  // samples 136..208, from FIFO_LOST_PKT
  LONGS_EQUAL(0, count_kind(ev, n, SourceEventKind::kTimestampGap));
  LONGS_EQUAL(8, rig->read(out));
  LONGS_EQUAL(209, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  n = drain_events(*rig->src, ev);
  const SourceEvent* gap = find_kind(ev, n, SourceEventKind::kTimestampGap);
  CHECK_TRUE(gap != nullptr);
  LONGS_EQUAL(73, gap->lost_samples);
  LONGS_EQUAL(209 * 1000000, gap->time_ns);
  LONGS_EQUAL(73, rig->src->lost_samples());
}

TEST(HalIcm42688Source, ChipResetMidRunIsDetectedAndReinitialised) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  const int resets_after_start = rig->emu.resets();
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));
  rig->emu.power_on_reset();  // FIFO off, INT routing gone: no more edges
  LONGS_EQUAL(0, rig->read(out));
  LONGS_EQUAL(resets_after_start + 2, rig->emu.resets());  // its own + the driver's soft reset
  LONGS_EQUAL(1, rig->src->reinitialisations());
  SourceEvent ev[8];
  int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(2, n);
  CHECK_TRUE(ev[0].kind == SourceEventKind::kDataReadyTimeout);
  CHECK_TRUE(ev[1].kind == SourceEventKind::kReinitialised);
  CHECK_TRUE(ev[1].status.code == ErrorCode::kChipReset);
  STRCMP_EQUAL(
      "ICM-42688-P on /dev/spidev0.0 lost its configuration (register 0x16 reads 0x00, expected "
      "0x40): it reset itself (power dip?)",
      message(ev[1].status).c_str());
  // Samples 8..107 went nowhere while the chip was unconfigured.
  LONGS_EQUAL(8, rig->read(out));
  LONGS_EQUAL(108, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  LONGS_EQUAL(0, out[1].flags & kFlagGapBefore);
  n = drain_events(*rig->src, ev);
  LONGS_EQUAL(1, n);
  CHECK_TRUE(ev[0].kind == SourceEventKind::kTimestampGap);
  LONGS_EQUAL(100, ev[0].lost_samples);
  LONGS_EQUAL(100, rig->src->lost_samples());
}

TEST(HalIcm42688Source, RepeatedEioReinitialisesAfterMaxConsecutiveFailures) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());  // max_consecutive_failures = 3
  CHECK_TRUE(rig->src->start().ok());
  const int resets_after_start = rig->emu.resets();
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));
  for (int i = 0; i < 2; ++i) {
    rig->emu.fail_transfer(0, EIO);  // the INT_STATUS / FIFO_COUNT burst of this read
    LONGS_EQUAL(0, rig->read(out));
    LONGS_EQUAL(i + 1, rig->src->consecutive_failures());
  }
  LONGS_EQUAL(resets_after_start, rig->emu.resets());  // not yet
  rig->emu.fail_transfer(0, EIO);
  LONGS_EQUAL(0, rig->read(out));  // third failure: probe, reset, configure again
  LONGS_EQUAL(resets_after_start + 1, rig->emu.resets());
  SourceEvent ev[8];
  int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(4, n);
  LONGS_EQUAL(3, count_kind(ev, n, SourceEventKind::kBusError));
  CHECK_TRUE(ev[3].kind == SourceEventKind::kReinitialised);
  LONGS_EQUAL(EIO, ev[3].status.err);
  STRCMP_EQUAL("read of register 0x2D on /dev/spidev0.0 failed: Input/output error (errno 5)",
               message(ev[0].status).c_str());
  // The failed reads left the FIFO above the watermark, so after the first (samples 8..15)
  // each next edge came one sample later (16, 17). The reset emptied the FIFO: 8..17 lost.
  LONGS_EQUAL(8, rig->read(out));
  LONGS_EQUAL(18, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  n = drain_events(*rig->src, ev);
  LONGS_EQUAL(1, n);
  LONGS_EQUAL(10, ev[0].lost_samples);
  LONGS_EQUAL(10, rig->src->lost_samples());
}

TEST(HalIcm42688Source, WrongWhoAmIAndAllFFFailStart) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  rig->emu.set_who_am_i(0x70);
  Status s = rig->src->start();
  CHECK_TRUE(s.code == ErrorCode::kWrongId);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/spidev0.0 reads 0x70, expected 0x47 (ICM-42688-P): check wiring, chip "
      "select and the 'chip' setting; 0x70 is the WHO_AM_I of the MPU-6500",
      message(s).c_str());
  rig->emu.set_who_am_i(0x47);
  rig->emu.set_disconnected(true);
  s = rig->src->start();
  CHECK_TRUE(s.code == ErrorCode::kDisconnected);
  ImuSample out[8];
  LONGS_EQUAL(-1, rig->read(out, 8));  // not started
}

TEST(HalIcm42688Source, DisconnectMidRunEndsInTheWhoAmIError) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));
  rig->emu.set_disconnected(true);
  int reads = 0;
  while (rig->read(out) >= 0 && reads < 20) ++reads;
  // every read: all-0xFF FIFO, configuration gone, re-initialisation fails; fatal after
  // 2 x max_consecutive_failures attempts
  LONGS_EQUAL(5, reads);
  CHECK_TRUE(rig->last_error.code == ErrorCode::kDisconnected);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/spidev0.0 reads 0xFF, expected 0x47 (ICM-42688-P): no chip answers (bus "
      "line floating high): check power, wiring and the device path",
      message(rig->last_error).c_str());
}

TEST(HalIcm42688Source, BadHeaderDropsTheBatchAndTheGapIsCountedFromChipTimestamps) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));
  const std::uint8_t junk[16] = {0x10};  // a 20-bit packet header: not what was configured
  rig->emu.push_raw_fifo(junk, 16);
  LONGS_EQUAL(0, rig->read(out));  // junk + samples 8..14 reach the watermark; all dropped
  LONGS_EQUAL(8, rig->read(out));
  LONGS_EQUAL(15, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  SourceEvent ev[8];
  const int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(1, count_kind(ev, n, SourceEventKind::kBadHeader));
  const SourceEvent* gap = find_kind(ev, n, SourceEventKind::kTimestampGap);
  CHECK_TRUE(gap != nullptr);
  LONGS_EQUAL(7, gap->lost_samples);  // 8..14
  LONGS_EQUAL(7, rig->src->lost_samples());
}

TEST(HalIcm42688Source, InvalidSampleIsReported) {
  std::unique_ptr<IcmRig> rig(make_icm_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[128];
  LONGS_EQUAL(8, rig->read(out));
  rig->emu.push_invalid_sample();
  LONGS_EQUAL(7, rig->read(out));  // the invalid packet counts towards the watermark
  LONGS_EQUAL(8, sample_index(out[0]));
  SourceEvent ev[8];
  const int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(1, n);
  CHECK_TRUE(ev[0].kind == SourceEventKind::kInvalidSample);
  LONGS_EQUAL(1, ev[0].lost_samples);
  LONGS_EQUAL(0, rig->src->lost_samples());  // no output tick was lost (chip timestamps)
}

TEST_GROUP(HalMpuSource){};

TEST(HalMpuSource, PerSamplePulsesMakeWatermarkBatchesAtTruthTimes) {
  std::unique_ptr<MpuRig> rig(make_mpu_rig());
  CHECK_TRUE(rig->src->start().ok());
  LONGS_EQUAL(0x01, rig->emu.reg(0x38));  // INT_ENABLE data ready (docs/hal.md#register-facts)
  LONGS_EQUAL(0x00, rig->emu.reg(0x37));  // active high for a rising edge
  LONGS_EQUAL(0, rig->emu.reg(0x19));     // 1 kHz / (0 + 1)
  STRCMP_EQUAL("MPU-6050 on /dev/i2c-1", rig->src->name());
  ImuSample out[64];
  std::int64_t expect = 0;
  for (int r = 0; r < 5; ++r) {
    LONGS_EQUAL(8, rig->read(out, 64));
    for (int i = 0; i < 8; ++i, ++expect) {
      LONGS_EQUAL(expect, sample_index(out[i]));
      LONGS_EQUAL(expect * 1000000, out[i].time_ns);
      DOUBLES_EQUAL(25.0, out[i].temperature_c, 0.5 / 340.0 + 1e-4);
    }
  }
  SourceEvent ev[4];
  LONGS_EQUAL(0, drain_events(*rig->src, ev));
}

TEST(HalMpuSource, OverflowDropsTheBatchAndTheHostClockCountsTheLoss) {
  std::unique_ptr<MpuRig> rig(make_mpu_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[64];
  LONGS_EQUAL(8, rig->read(out, 64));  // 0..7
  rig->emu.faults().set_int_stuck(true);
  LONGS_EQUAL(0, rig->read(out, 64));  // 8..107: the 1024-byte FIFO overflows
  LONGS_EQUAL(0, rig->read(out, 64));  // 108..207
  rig->emu.faults().set_int_stuck(false);
  LONGS_EQUAL(0, rig->read(out, 64));  // 208..215 raise 8 edges; FIFO_OFLOW: batch dropped
  SourceEvent ev[8];
  int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(2, count_kind(ev, n, SourceEventKind::kDataReadyTimeout));
  const SourceEvent* ovf = find_kind(ev, n, SourceEventKind::kFifoOverflow);
  CHECK_TRUE(ovf != nullptr);
  LONGS_EQUAL(1024 / 12, ovf->lost_samples);  // at least the dropped batch
  LONGS_EQUAL(8, rig->read(out, 64));
  LONGS_EQUAL(216, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  n = drain_events(*rig->src, ev);
  LONGS_EQUAL(1, n);
  CHECK_TRUE(ev[0].kind == SourceEventKind::kTimestampGap);
  LONGS_EQUAL(216 - 8, ev[0].lost_samples);  // 8..215
  LONGS_EQUAL(208, rig->src->lost_samples());
}

TEST(HalMpuSource, ChipResetMidRunIsDetectedAndReinitialised) {
  std::unique_ptr<MpuRig> rig(make_mpu_rig());
  CHECK_TRUE(rig->src->start().ok());
  ImuSample out[64];
  LONGS_EQUAL(8, rig->read(out, 64));
  rig->emu.power_on_reset();  // asleep, FIFO off: no pulses
  LONGS_EQUAL(0, rig->read(out, 64));
  SourceEvent ev[8];
  int n = drain_events(*rig->src, ev);
  LONGS_EQUAL(2, n);
  CHECK_TRUE(ev[1].kind == SourceEventKind::kReinitialised);
  LONGS_EQUAL(0x6B, ev[1].status.reg);  // PWR_MGMT_1 reads 0x40 (asleep) instead of 0x01
  LONGS_EQUAL(0x40, ev[1].status.actual);
  LONGS_EQUAL(8, rig->read(out, 64));
  LONGS_EQUAL(108, sample_index(out[0]));
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  LONGS_EQUAL(100, rig->src->lost_samples());
}

TEST(HalMpuSource, RepeatedEioReinitialises) {
  std::unique_ptr<MpuRig> rig(make_mpu_rig());
  CHECK_TRUE(rig->src->start().ok());
  const int resets = rig->emu.resets();
  ImuSample out[64];
  LONGS_EQUAL(8, rig->read(out, 64));
  for (int i = 0; i < 3; ++i) {
    rig->emu.fail_transfer(1, EIO);  // FIFO_COUNT read of this read
    LONGS_EQUAL(0, rig->read(out, 64));
  }
  LONGS_EQUAL(resets + 1, rig->emu.resets());
  LONGS_EQUAL(1, rig->src->reinitialisations());
  LONGS_EQUAL(8, rig->read(out, 64));
  LONGS_EQUAL(32, sample_index(out[0]));
  LONGS_EQUAL(24, rig->src->lost_samples());
}

TEST(HalMpuSource, Icm20602VariantReadsTemperatureFromItsFifo) {
  DeviceConfig c = mpu_config();
  c.chip = ChipKind::kIcm20602;
  c.bus = BusKind::kSpi;
  std::unique_ptr<MpuRig> rig(make_mpu_rig(c, jt::sim::MpuModel::kIcm20602));
  CHECK_TRUE(rig->src->start().ok());
  LONGS_EQUAL(0x50, rig->emu.reg(0x6A));  // FIFO enable + I2C_IF_DIS on SPI (reset bit clears)
  ImuSample out[64];
  LONGS_EQUAL(8, rig->read(out, 64));
  LONGS_EQUAL(3, sample_index(out[3]));
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[3].accel_sensor_mps2[2], 1e-4);
  DOUBLES_EQUAL(25.0, out[3].temperature_c, 0.5 / 326.8 + 1e-4);
}

TEST(HalMpuSource, WrongIdAndAllFFFailStart) {
  std::unique_ptr<MpuRig> rig(make_mpu_rig());
  rig->emu.set_who_am_i(0x71);  // an MPU-9250 on the bus, mpu6050 configured
  Status s = rig->src->start();
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/i2c-1 reads 0x71, expected 0x68 (MPU-6050): check wiring, chip select "
      "and the 'chip' setting; 0x71 is the WHO_AM_I of the MPU-9250",
      message(s).c_str());
  rig->emu.set_who_am_i(0x68);
  rig->emu.set_disconnected(true);
  s = rig->src->start();
  CHECK_TRUE(s.code == ErrorCode::kDisconnected);
  rig->emu.set_disconnected(false);
  CHECK_TRUE(rig->src->start().ok());
}
