#include "vision/image_threads.hpp"

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace stentsew::vision {

void setImageThreads(int threads) {
  if (threads < 0) throw std::invalid_argument("setImageThreads: " + std::to_string(threads) + " threads");
  // OpenCV: a negative count restores its default.
  cv::setNumThreads(threads == 0 ? -1 : threads);
}

int imageThreads() { return cv::getNumThreads(); }

}  // namespace stentsew::vision
