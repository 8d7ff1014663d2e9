#include "vision/image_threads.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

namespace {

using namespace stentsew;

TEST(ImageThreads, OneMeansSequentialAndZeroRestoresTheDefault) {
  vision::setImageThreads(0);
  const int default_threads = vision::imageThreads();
  EXPECT_GE(default_threads, 1);
  vision::setImageThreads(1);
  EXPECT_EQ(vision::imageThreads(), 1);
  vision::setImageThreads(0);
  EXPECT_EQ(vision::imageThreads(), default_threads);
  EXPECT_THROW(vision::setImageThreads(-1), std::invalid_argument);
  EXPECT_EQ(vision::imageThreads(), default_threads);
}

}  // namespace
