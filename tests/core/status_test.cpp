// The one error convention: Status and Result<T> carry success, a value, or a reason.
#include "heed/core/status.hpp"

#include <memory>
#include <string>

#include <gtest/gtest.h>

namespace {

heed::Status check_positive(int v) {
  if (v <= 0) return heed::Error{"value " + std::to_string(v) + " is not positive"};
  return {};
}

heed::Result<int> half(int v) {
  if (v % 2 != 0) return heed::Error{"odd: " + std::to_string(v)};
  return v / 2;
}

heed::Result<int> quarter(int v) {
  auto h = half(v);
  if (!h) return h.status();  // a failure is passed on unchanged
  return half(*h);
}

TEST(Status, SuccessHasNoMessageAndFailureKeepsIt) {
  const heed::Status ok = check_positive(3);
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(static_cast<bool>(ok));
  EXPECT_EQ(ok.message(), "");
  const heed::Status bad = check_positive(-2);
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(static_cast<bool>(bad));
  EXPECT_EQ(bad.message(), "value -2 is not positive");
}

TEST(Result, CarriesAValueOrTheReason) {
  auto r = half(8);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 4);
  EXPECT_EQ(r.value(), 4);
  EXPECT_EQ(r.message(), "");
  EXPECT_TRUE(r.status().ok());

  auto e = half(7);
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.message(), "odd: 7");
  EXPECT_EQ(e.status().message(), "odd: 7");
}

TEST(Result, PassesAFailureOnThroughStatus) {
  EXPECT_EQ(*quarter(12), 3);
  EXPECT_EQ(quarter(6).message(), "odd: 3");  // the inner failure, unchanged
  EXPECT_EQ(quarter(5).message(), "odd: 5");
}

TEST(Result, HoldsMoveOnlyValues) {
  heed::Result<std::unique_ptr<int>> r = std::make_unique<int>(5);
  ASSERT_TRUE(r);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 5);
  heed::Result<std::unique_ptr<int>> e = heed::Error{"none"};
  EXPECT_EQ(e.message(), "none");
}

}  // namespace
