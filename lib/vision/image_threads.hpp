#pragma once
// How many worker threads the image processing (OpenCV's parallel loops: thresholds, blurs,
// pyramids, optical flow) may use in this process. 0: OpenCV's default (one per core).
// Several runs side by side on few cores go faster with 1 each: the loops' threads then do
// not wait on one another's cores.
namespace stentsew::vision {

void setImageThreads(int threads);  // precondition: threads >= 0
int imageThreads();                 // as OpenCV reports it

}  // namespace stentsew::vision
