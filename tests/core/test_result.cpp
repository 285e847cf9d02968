// jt::Status / jt::Result (core/result.hpp): the one result type of every library (issue 13).
#include <string>

#include "jumptrack/core/result.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

TEST_GROUP(Result){};

TEST(Result, SuccessIsOkWithEmptyMessage) {
  const jt::Status s = jt::Status::success();
  CHECK_TRUE(s.ok());
  CHECK_TRUE(static_cast<bool>(s));
  STRCMP_EQUAL("", s.message().c_str());
}

TEST(Result, HostFailureKeepsItsTextWithFileAndLine) {
  const jt::Status s = jt::Status::failure("cal.toml:3: unknown key 'gyro.bias_dps'");
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.code == jt::ErrorCode::kFailed);
  STRCMP_EQUAL("cal.toml:3: unknown key 'gyro.bias_dps'", s.message().c_str());
  char buf[16];  // format_status truncates to the caller's buffer
  STRCMP_EQUAL("cal.toml:3: unk", jt::format_status(s, buf, sizeof buf));
}

TEST(Result, StructuredCauseFormatsAsTheHalLine) {
  const jt::Status s =
      jt::make_error(jt::ErrorCode::kOs, jt::BusOp::kRead, 5, 0x2E, "/dev/spidev0.0");
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.text.empty());  // the HAL stores no text
  STRCMP_EQUAL("read of register 0x2E on /dev/spidev0.0 failed: Input/output error (errno 5)",
               s.message().c_str());
  char buf[128];
  STRCMP_EQUAL(s.message().c_str(), jt::format_status(s, buf, sizeof buf));
}

TEST(Result, ResultCarriesAValueOrTheFailure) {
  const jt::Result<int> good = 42;
  CHECK_TRUE(good.ok());
  LONGS_EQUAL(42, good.value());

  jt::Status cause = jt::make_error(jt::ErrorCode::kWrongId, jt::BusOp::kRead, 0, 0x75, "/dev/x");
  cause.expected = 0x47;
  cause.actual = 0x12;
  cause.chip = "ICM-42688-P";
  const jt::Result<int> bad = cause;
  CHECK_FALSE(bad.ok());
  LONGS_EQUAL(0x12, bad.actual);  // the cause survives the conversion
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/x reads 0x12, expected 0x47 (ICM-42688-P): check wiring, chip "
      "select and the 'chip' setting; 0x12 is the WHO_AM_I of the ICM-20602",
      bad.message().c_str());
}
