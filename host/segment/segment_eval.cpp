#include "host/segment/segment_eval.h"

#include <opencv2/bgsegm.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "engine/error.h"

namespace hg {

void SegmentScore::add(const uint8_t* pred, const uint8_t* truth, const uint8_t* ignore, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (ignore && ignore[i]) continue;
    const bool p = pred[i] != 0, t = truth[i] != 0;
    tp += p && t;
    fp += p && !t;
    fn += !p && t;
    tn += !p && !t;
  }
}

void SegmentScore::add(const SegmentScore& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
}

double SegmentScore::fMeasure() const {
  const double d = 2.0 * double(tp) + double(fp) + double(fn);
  return d > 0 ? 2.0 * double(tp) / d : 1.0;
}

double SegmentScore::pwc() const {
  const double all = double(tp + fp + fn + tn);
  return all > 0 ? 100.0 * double(fp + fn) / all : 0.0;
}

nlohmann::json SegmentScore::toJson() const {
  return {{"tp", tp},       {"fp", fp},        {"fn", fn},
          {"tn", tn},       {"precision", precision()}, {"recall", recall()},
          {"f_measure", fMeasure()}, {"pwc", pwc()}};
}

namespace {

class OpenCvPeer : public PeerSubtractor {
 public:
  explicit OpenCvPeer(cv::Ptr<cv::BackgroundSubtractor> s) : s_(std::move(s)) {}
  void apply(const uint8_t* rgb, uint32_t w, uint32_t h, std::vector<uint8_t>& fg) override {
    const cv::Mat in(int(h), int(w), CV_8UC3, const_cast<uint8_t*>(rgb));
    cv::cvtColor(in, bgr_, cv::COLOR_RGB2BGR);
    s_->apply(bgr_, mask_);
    fg.resize(size_t(w) * h);
    // MOG2 and KNN mark shadows 127: background, as their users read them.
    for (int y = 0; y < int(h); ++y) {
      const uint8_t* m = mask_.ptr<uint8_t>(y);
      for (int x = 0; x < int(w); ++x) fg[size_t(y) * w + x] = m[x] > 127 ? 255 : 0;
    }
  }

 private:
  cv::Ptr<cv::BackgroundSubtractor> s_;
  cv::Mat bgr_, mask_;
};

}  // namespace

std::vector<std::string> peerNames() { return {"mog2", "knn", "cnt", "gsoc"}; }

std::unique_ptr<PeerSubtractor> makePeer(const std::string& name) {
  if (name == "mog2") return std::make_unique<OpenCvPeer>(cv::createBackgroundSubtractorMOG2());
  // MOG2 with another variance threshold (the squared Mahalanobis distance at which a pixel
  // matches a component; OpenCV's default is 16): mog2-vtN, N in 1..1000, for a peer's sweep.
  if (name.rfind("mog2-vt", 0) == 0) {
    const std::string digits = name.substr(7);
    if (!digits.empty() && digits.size() <= 4 && digits.find_first_not_of("0123456789") == std::string::npos) {
      const int vt = std::stoi(digits);
      if (vt >= 1 && vt <= 1000) return std::make_unique<OpenCvPeer>(cv::createBackgroundSubtractorMOG2(500, vt, true));
    }
  }
  if (name == "knn") return std::make_unique<OpenCvPeer>(cv::createBackgroundSubtractorKNN());
  if (name == "cnt") return std::make_unique<OpenCvPeer>(cv::bgsegm::createBackgroundSubtractorCNT());
  if (name == "gsoc") return std::make_unique<OpenCvPeer>(cv::bgsegm::createBackgroundSubtractorGSOC());
  throw InputError("unknown peer '" + name + "' (mog2, mog2-vtN with N in 1..1000, knn, cnt, gsoc)");
}

}  // namespace hg
