// PLACEHOLDER: replaced by its owner before landing.
#include <gtest/gtest.h>
#include <ros/ros.h>
TEST(Placeholder, Fails) { FAIL() << "not written yet"; }
int main(int argc, char** argv) { testing::InitGoogleTest(&argc, argv); ros::init(argc, argv, "t"); return RUN_ALL_TESTS(); }
