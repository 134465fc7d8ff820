#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "storage/cloud_codec.hpp"
#include "storage/morton.hpp"
#include "store_helpers.hpp"

using artslam::PointCloud;
using artslam::storage::CloudCodecOptions;
using artslam::storage::cloud_blob_info;
using artslam::storage::decode_cloud;
using artslam::storage::encode_cloud;
using artslam::storage::encode_cloud_exact;
using artslam::storage::MortonCode;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::random_cloud;

namespace {

// For each point of `a` (in any order), the distance to the same point in `b`, matched by sorting both.
// The codec reorders points, so the test matches each decoded point to its original: every original
// point must have a decoded one within the bound, and counts must agree.
double max_coordinate_error(const PointCloud& original, const PointCloud& decoded) {
  // Brute force on small clouds: each original's nearest decoded point, per coordinate.
  double worst = 0;
  for (const auto& p : original.points) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : decoded.points) best = std::min(best, static_cast<double>((p - q).cwiseAbs().maxCoeff()));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST(MortonCode, RoundTripsUnequalWidths) {
  const MortonCode m({18, 17, 9});
  EXPECT_EQ(m.total_bits(), 44);
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t x = rng() & 0x3FFFF, y = rng() & 0x1FFFF, z = rng() & 0x1FF;
    const auto back = m.decode(m.encode(x, y, z));
    ASSERT_EQ(back[0], x);
    ASSERT_EQ(back[1], y);
    ASSERT_EQ(back[2], z);
    ASSERT_LT(m.encode(x, y, z), std::uint64_t{1} << 44);
  }
  // Level order: x is the lowest bit, then y, then z.
  EXPECT_EQ(m.encode(1, 0, 0), 1u);
  EXPECT_EQ(m.encode(0, 1, 0), 2u);
  EXPECT_EQ(m.encode(0, 0, 1), 4u);
}

TEST(CloudCodec, RoundTripWithinHalfTheQuantum) {
  const auto cloud = random_cloud(2000, 1, 40.0);
  for (double quantum : {0.001, 0.01, 0.05}) {
    CloudCodecOptions options;
    options.quantum = quantum;
    const auto blob = encode_cloud(*cloud, options);
    const PointCloud back = decode_cloud(blob);
    ASSERT_EQ(back.size(), cloud->size());
    // Half the quantum, plus float32 rounding of coordinates up to 40 m (ulp 3.8e-6).
    EXPECT_LE(max_coordinate_error(*cloud, back), quantum / 2 + 4e-6) << quantum;
    EXPECT_GT(max_coordinate_error(*cloud, back), quantum / 10) << "the error bound should be tight";
    EXPECT_DOUBLE_EQ(cloud_blob_info(blob).quantum, quantum);
  }
}

TEST(CloudCodec, KeepsIntensityWithEachPoint) {
  // Points far apart with distinct intensities: after reordering each must still carry its own.
  PointCloud cloud;
  for (int i = 0; i < 50; ++i) {
    cloud.points.emplace_back(static_cast<float>((i * 37) % 50), static_cast<float>(i), 0.f);
    cloud.intensity.push_back(static_cast<float>(i));  // 0 .. 49: 8-bit levels of 49/255
  }
  const PointCloud back = decode_cloud(encode_cloud(cloud));
  ASSERT_EQ(back.intensity.size(), 50u);
  const double step = 49.0 / 255.0;
  for (std::size_t j = 0; j < back.size(); ++j) {
    const int i = static_cast<int>(std::lround(back.points[j].y()));
    EXPECT_NEAR(back.intensity[j], static_cast<float>(i), step / 2 + 1e-5) << i;
  }
}

TEST(CloudCodec, EightBitIntensityOfByteSensorsIsExact) {
  PointCloud cloud;
  for (int i = 0; i < 256; ++i) {
    cloud.points.emplace_back(static_cast<float>(i) * 0.1f, 0.f, 0.f);
    cloud.intensity.push_back(static_cast<float>(i));
  }
  const PointCloud back = decode_cloud(encode_cloud(cloud));
  for (std::size_t j = 0; j < back.size(); ++j)
    EXPECT_EQ(back.intensity[j], std::round(back.points[j].x() / 0.1f));
}

TEST(CloudCodec, TimeIsKeptToSixteenBits) {
  auto cloud = *random_cloud(500, 4, 20.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.time.push_back(0.1f * static_cast<float>(i) / 500.f);
  const PointCloud back = decode_cloud(encode_cloud(cloud));
  ASSERT_EQ(back.time.size(), cloud.size());
  float lo = 1, hi = -1;
  for (float t : back.time) lo = std::min(lo, t), hi = std::max(hi, t);
  EXPECT_NEAR(lo, 0.f, 1e-7);
  EXPECT_NEAR(hi, cloud.time.back(), 1e-7);
}

TEST(CloudCodec, EmptySingleAndDuplicatePoints) {
  EXPECT_EQ(decode_cloud(encode_cloud(PointCloud{})).size(), 0u);
  PointCloud one;
  one.points.emplace_back(1.25f, -3.5f, 7.f);
  const PointCloud back = decode_cloud(encode_cloud(one));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back.points[0], one.points[0]);  // the origin is the point itself
  PointCloud same;
  for (int i = 0; i < 10; ++i) same.points.emplace_back(2.f, 2.f, 2.f), same.intensity.push_back(0.5f);
  const PointCloud back_same = decode_cloud(encode_cloud(same));
  ASSERT_EQ(back_same.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(back_same.points[i], same.points[i]);
    EXPECT_EQ(back_same.intensity[i], 0.5f);
  }
}

TEST(CloudCodec, HugeExtentCoarsensTheGridInsteadOfFailing) {
  PointCloud cloud;
  cloud.points.emplace_back(-1e6f, 0.f, 0.f);
  cloud.points.emplace_back(1e6f, 5e5f, 1e5f);
  cloud.points.emplace_back(3.f, 4.f, 5.f);
  const auto blob = encode_cloud(cloud);
  const double quantum = cloud_blob_info(blob).quantum;
  EXPECT_GT(quantum, 0.001);
  EXPECT_LT(quantum, 1.0);
  const PointCloud back = decode_cloud(blob);
  EXPECT_LE(max_coordinate_error(cloud, back), quantum / 2 + 0.07);  // float32 ulp at 1e6 is 0.0625
}

TEST(CloudCodec, SortedDeltasMakeCompactBlobs) {
  // A dense 1 mm cloud of a 20 m square: far fewer bytes than the 16 of float xyz + intensity.
  const auto cloud = random_cloud(20000, 5, 10.0);
  const auto blob = encode_cloud(*cloud);
  const double per_point = static_cast<double>(blob.size()) / 20000.0;
  EXPECT_LT(per_point, 6.0);
  EXPECT_GT(per_point, 3.0);
}

TEST(CloudCodec, RejectsNonFiniteInput) {
  PointCloud cloud;
  cloud.points.emplace_back(0.f, std::numeric_limits<float>::quiet_NaN(), 0.f);
  const auto f = failure_of([&] { encode_cloud(cloud); });
  EXPECT_EQ(f.code, StoreErrc::kInvalid);
  EXPECT_NE(f.message.find("point 0"), std::string::npos) << f.message;
  PointCloud mismatched = *random_cloud(3, 1);
  mismatched.intensity.pop_back();
  EXPECT_EQ(failure_of([&] { encode_cloud(mismatched); }).code, StoreErrc::kInvalid);
}

TEST(CloudCodec, DamagedBlobsAreClearErrorsNeverCrashes) {
  const auto cloud = random_cloud(300, 6, 30.0);
  auto blob = encode_cloud(*cloud);
  for (std::size_t n = 0; n < blob.size(); ++n) {
    const std::vector<std::uint8_t> cut(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(n));
    const auto f = failure_of([&] { decode_cloud(cut, "test cloud"); });
    ASSERT_TRUE(f.thrown) << "truncated to " << n;
    ASSERT_EQ(f.code, StoreErrc::kBadFile);
    ASSERT_NE(f.message.find("test cloud"), std::string::npos);
  }
  auto extra = blob;
  extra.push_back(0);
  EXPECT_TRUE(failure_of([&] { decode_cloud(extra); }).thrown);
  // Flipped bytes: either decoded (to something) or refused, never a crash or a read out of bounds.
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    auto bad = blob;
    bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    try {
      decode_cloud(bad);
    } catch (const artslam::storage::StoreError&) {
    }
  }
}

// The inbox's blob: the upload bit for bit and in its own order; damage is a clear error.
TEST(CloudCodec, ExactBlobsKeepTheCloudBitForBit) {
  auto cloud = *random_cloud(700, 8, 60.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.time.push_back(1e-4f * static_cast<float>(i) + 1e-9f);
  const auto blob = encode_cloud_exact(cloud);
  const PointCloud back = decode_cloud(blob);
  ASSERT_EQ(back.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(back.points[i], cloud.points[i]) << i;
    EXPECT_EQ(back.time[i], cloud.time[i]) << i;
    if (cloud.has_intensity()) {
      EXPECT_EQ(back.intensity[i], cloud.intensity[i]) << i;
    }
  }
  const auto info = cloud_blob_info(blob);
  EXPECT_EQ(info.points, cloud.size());
  EXPECT_EQ(info.quantum, 0.0);
  EXPECT_TRUE(info.time);
  EXPECT_TRUE(decode_cloud(encode_cloud_exact(PointCloud{})).empty());
  for (std::size_t n = 0; n < blob.size(); n += 37) {
    const std::vector<std::uint8_t> cut(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(n));
    const auto f = failure_of([&] { decode_cloud(cut, "test scan"); });
    ASSERT_TRUE(f.thrown) << "truncated to " << n;
    ASSERT_EQ(f.code, StoreErrc::kBadFile);
  }
  PointCloud nan;
  nan.points.emplace_back(0.f, 0.f, std::numeric_limits<float>::infinity());
  EXPECT_EQ(failure_of([&] { encode_cloud_exact(nan); }).code, StoreErrc::kInvalid);
}
