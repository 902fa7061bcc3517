// gtest for rl2/ros/tf_wait.h: the wait for a scan's transform polls on the wall clock, so it
// ends when the transform comes, and while the ROS clock (the simulator's /clock) stands still
// it gives up after kStoppedClockWait of wall time; tf2's own wait sleeps until the clock moves.
#include "rl2/ros/tf_wait.h"

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/time.h>

#include <chrono>
#include <thread>

namespace {

geometry_msgs::TransformStamped link(const std::string& parent, const std::string& child, double stamp) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.header.stamp = ros::Time(stamp);
  t.transform.rotation.w = 1.0;
  return t;
}

class TfWait : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::Time::init();                   // ros::Time without a node ...
    ros::Time::setNow(ros::Time(10.0));  // ... on simulated time, standing still for the whole test
    buffer_.setTransform(link("odom", "base_footprint", 10.0), "test");
    buffer_.setTransform(link("odom", "base_footprint", 10.1), "test");
  }
  tf2_ros::Buffer buffer_;
};

TEST_F(TfWait, ReturnsAtOnceWhenTheTransformIsThere) {
  const double waited = rl2::ros_glue::waitForTransform(buffer_, "odom", "base_footprint", ros::Time(10.05), 1.0);
  EXPECT_LT(waited, 0.5);  // no wait; the bound is loose so that a slow host cannot fail it
  EXPECT_TRUE(buffer_.canTransform("odom", "base_footprint", ros::Time(10.05)));
}

TEST_F(TfWait, GivesUpOnTheWallClockWhileTheRosClockStandsStill) {
  const double waited = rl2::ros_glue::waitForTransform(buffer_, "odom", "base_footprint", ros::Time(10.3), 0.05);
  EXPECT_GE(waited, 0.9 * rl2::ros_glue::kStoppedClockWait);  // the ROS timeout never came ...
  EXPECT_LT(waited, 5.0 * rl2::ros_glue::kStoppedClockWait);  // ... and it came back, ROS time still at 10 s
  EXPECT_EQ(ros::Time::now(), ros::Time(10.0));
  EXPECT_FALSE(buffer_.canTransform("odom", "base_footprint", ros::Time(10.3)));
}

TEST_F(TfWait, EndsWhenTheTransformComesFromAnotherThread) {
  std::thread late([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    buffer_.setTransform(link("odom", "base_footprint", 10.3), "test");
  });
  const double waited = rl2::ros_glue::waitForTransform(buffer_, "odom", "base_footprint", ros::Time(10.3), 10.0);
  late.join();
  EXPECT_GE(waited, 0.015);  // it did wait for the transform ...
  EXPECT_LT(waited, 5.0);    // ... and not for its 10 s timeout
  EXPECT_TRUE(buffer_.canTransform("odom", "base_footprint", ros::Time(10.3)));
}

TEST_F(TfWait, TheLookupAfterAFailedWaitThrows) {
  const double waited = rl2::ros_glue::waitForTransform(buffer_, "map", "base_footprint", ros::Time(10.05), 0.02);
  EXPECT_GE(waited, 0.9 * rl2::ros_glue::kStoppedClockWait);  // the ROS clock stands still here
  EXPECT_THROW(buffer_.lookupTransform("map", "base_footprint", ros::Time(10.05)), tf2::TransformException);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
