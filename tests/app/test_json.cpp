// The one JSON writer (json.hpp) against hand-written expected texts: escaping, number formats,
// spacing, fragments; and that a dataset report with a control character stays valid JSON.
#include <cmath>
#include <limits>
#include <string>

#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/json.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt::app;

TEST_GROUP(Json){};

TEST(Json, QuoteEscapesQuoteBackslashAndControlCharacters) {
  STRCMP_EQUAL("\"plain\"", json::quote("plain").c_str());
  STRCMP_EQUAL("\"a\\\"b\\\\c\"", json::quote("a\"b\\c").c_str());
  STRCMP_EQUAL("\"tab\\u0009nl\\u000a\\u001f\"", json::quote("tab\tnl\n\x1f").c_str());
  STRCMP_EQUAL("\"caf\xc3\xa9\"", json::quote("caf\xc3\xa9").c_str());  // UTF-8 passes through
}

TEST(Json, NumbersAsTheOutputsDocumentThem) {
  STRCMP_EQUAL("0.123456789", json::number(0.1234567891234).c_str());  // %.9g
  STRCMP_EQUAL("1e-12", json::number(1e-12).c_str());
  STRCMP_EQUAL("null", json::number(std::numeric_limits<double>::quiet_NaN()).c_str());
  STRCMP_EQUAL("null", json::number(-std::numeric_limits<double>::infinity()).c_str());
  STRCMP_EQUAL("9.80665", json::number(jt::kStandardGravity_mps2, {10, false, true}).c_str());
  STRCMP_EQUAL("2.0",
               json::number(2.0, {10, false, true}).c_str());  // calibration: integral with ".0"
  STRCMP_EQUAL("1e+20", json::number(1e20, {10, false, true}).c_str());
  STRCMP_EQUAL("-0.1000000", json::number(-0.1, {7, true, false}).c_str());  // run --stream
}

TEST(Json, SpacedAndCompactObjectsAndArrays) {
  json::Writer spaced;
  spaced.begin_object()
      .member("n", 3)
      .member("ok", true)
      .key("xs")
      .begin_array()
      .value(1.5)
      .value(2.0)
      .end_array();
  spaced.key("none").null().key("o").begin_object().end_object().end_object();
  STRCMP_EQUAL("{\"n\": 3, \"ok\": true, \"xs\": [1.5, 2], \"none\": null, \"o\": {}}",
               spaced.str().c_str());

  json::Writer compact(json::Spacing::kCompact, {6, false, false});
  compact.begin_object()
      .member("s", "x")
      .key("a")
      .begin_array()
      .value(1.0 / 3.0)
      .end_array()
      .end_object();
  STRCMP_EQUAL("{\"s\":\"x\",\"a\":[0.333333]}", compact.str().c_str());
}

TEST(Json, FragmentsSpliceIntoAnObject) {
  json::Writer fragment;
  fragment.key("dataset").begin_object().member("name", "x").end_object();
  STRCMP_EQUAL("\"dataset\": {\"name\": \"x\"}", fragment.str().c_str());
  json::Writer w;
  w.begin_object().member("a", 1).raw_members(fragment.str()).raw_members("").end_object();
  STRCMP_EQUAL("{\"a\": 1, \"dataset\": {\"name\": \"x\"}}", w.str().c_str());
  json::Writer only;
  only.begin_object().raw_members(fragment.str()).end_object();
  STRCMP_EQUAL("{\"dataset\": {\"name\": \"x\"}}", only.str().c_str());
}

TEST(Json, DatasetReportEscapesAControlCharacterInATrialName) {
  DatasetReport r;
  r.dataset = "pyshoe";
  r.trial = "a\tb";  // was written raw before the one writer: invalid JSON
  const std::string j = dataset_report_json(r);
  STRCMP_EQUAL(
      "\"dataset\": {\"name\": \"pyshoe\", \"trial\": \"a\\u0009b\", \"segments\": 0, "
      "\"rejected_segments\": 0, \"metrics\": {}, \"rests\": [], \"notes\": []}",
      j.c_str());
}
