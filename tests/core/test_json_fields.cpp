// Strict JSON reading (core/json_fields.h): fields read are known, any other is an error naming it.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/error.h"
#include "core/json_fields.h"
#include "common/test_util.h"

namespace hocc {
namespace {

using json = nlohmann::json;

using test::error_of;

TEST(JsonFields, ReadsTypedFieldsAndRejectsUnknownOnes) {
  const json j = {{"name", "a"}, {"seed", 0}, {"x", 1.5}, {"none", nullptr}, {"obj", {{"k", 1}}}, {"typo", 2}};
  JsonFields f(j, "m.json: runs[0]");
  EXPECT_EQ(f.str("name"), "a");
  EXPECT_EQ(f.str("seed"), "0");  // a number where a string is expected: its JSON text
  EXPECT_EQ(f.str("absent", "dflt"), "dflt");
  EXPECT_FALSE(f.opt_str("none"));
  EXPECT_DOUBLE_EQ(f.num("x", 0), 1.5);
  EXPECT_TRUE(std::isnan(f.num("missing", NAN)));
  ASSERT_NE(f.opt("obj"), nullptr);
  EXPECT_EQ(f.opt("nothing"), nullptr);
  EXPECT_EQ(error_of([&] { f.finish(); }), "m.json: runs[0]: unknown field 'typo'");
  f.skip("typo");
  EXPECT_NO_THROW(f.finish());
}

TEST(JsonFields, ErrorsNameThePlaceAndTheField) {
  const json j = {{"name", true}, {"x", "1"}};
  JsonFields f(j, "m.json");
  EXPECT_EQ(error_of([&] { f.str("name"); }), "m.json: field 'name' must be a string");
  EXPECT_EQ(error_of([&] { f.num("x", 0); }), "m.json: field 'x' must be a finite number");
  EXPECT_EQ(error_of([&] { f.get("runs"); }), "m.json: missing field 'runs'");
  f.set_where("m.json: runs[1] (b)");
  EXPECT_EQ(error_of([&] { f.str("result"); }), "m.json: runs[1] (b): missing field 'result'");
  EXPECT_EQ(error_of([] { JsonFields(json::array(), "m.json: gallery"); }), "m.json: gallery: expected a JSON object");
  EXPECT_NE(error_of([] { read_json_file("absent.json", "manifest"); }).find("manifest: absent.json: file missing"),
            std::string::npos);
}

}  // namespace
}  // namespace hocc
