#include "host/capture/brep_preview.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/error.h"

namespace hg {

namespace {

cv::Scalar roleColour(FaceRole r) {  // BGR
  switch (r) {
    case FaceRole::Obstacle: return {40, 140, 255};
    case FaceRole::Floor: return {110, 110, 110};
    case FaceRole::Wall: return {200, 120, 60};
    case FaceRole::Robot: return {200, 60, 170};
  }
  return {255, 255, 255};
}

// One orthographic panel: axis a right, axis b up; `depthAxis` orders the faces (nearest last).
void drawPanel(cv::Mat& img, const CapturedBrep& brep, const Box3& cell, const std::vector<GroundTruthFace>* truth,
               int a, int b, int depthAxis, bool nearIsHigh) {
  const double sa = img.cols / (cell.hi(a) - cell.lo(a)), sb = img.rows / (cell.hi(b) - cell.lo(b));
  const double s = std::min(sa, sb);
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(int((p(a) - cell.lo(a)) * s), int(img.rows - 1 - (p(b) - cell.lo(b)) * s));
  };
  std::vector<size_t> order(brep.faces.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto depthOf = [&](size_t i) {
    double m = 0;
    for (const auto& v : brep.faces[i].outline) m += v(depthAxis);
    return brep.faces[i].outline.empty() ? 0.0 : m / brep.faces[i].outline.size();
  };
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return nearIsHigh ? depthOf(x) < depthOf(y) : depthOf(x) > depthOf(y);
  });
  for (size_t i : order) {
    const auto& f = brep.faces[i];
    // A wall facing the viewer would cover everything in front of it.
    if (f.role == FaceRole::Wall && std::abs(f.normal(depthAxis)) > 0.9) continue;
    std::vector<cv::Point> pts;
    for (const auto& v : f.outline) pts.push_back(px(v));
    if (pts.size() < 3) continue;
    const cv::Scalar c = roleColour(f.role);
    cv::Mat layer = img.clone();
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{pts}, c);
    cv::addWeighted(layer, 0.55, img, 0.45, 0, img);
    cv::polylines(img, pts, true, c * 0.6, 1, cv::LINE_AA);
  }
  if (truth)
    for (const auto& g : *truth) {
      std::vector<cv::Point> pts;
      for (const auto& v : g.outline) pts.push_back(px(v));
      cv::polylines(img, pts, true, {255, 255, 255}, 1, cv::LINE_AA);
    }
}

}  // namespace

void writeBrepPreview(const std::string& path, const CapturedBrep& brep, const Box3& cell,
                      const std::vector<GroundTruthFace>* truth, int panelSize) {
  const int n = std::max(64, panelSize);
  const double ex = cell.hi.x() - cell.lo.x(), ey = cell.hi.y() - cell.lo.y(), ez = cell.hi.z() - cell.lo.z();
  const int wTop = n, hTop = int(n * ey / ex), hFront = int(n * ez / ex);
  cv::Mat top(hTop, wTop, CV_8UC3, cv::Scalar(30, 30, 30)), front(hFront, wTop, CV_8UC3, cv::Scalar(30, 30, 30));
  drawPanel(top, brep, cell, truth, 0, 1, 2, true);
  drawPanel(front, brep, cell, truth, 0, 2, 1, false);
  cv::Mat sheet(std::max(hTop, hFront), 2 * wTop + 8, CV_8UC3, cv::Scalar(0, 0, 0));
  top.copyTo(sheet(cv::Rect(0, 0, wTop, hTop)));
  front.copyTo(sheet(cv::Rect(wTop + 8, 0, wTop, hFront)));
  cv::putText(sheet, "top", {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  cv::putText(sheet, "front (-y)", {wTop + 14, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  bool ok = false;
  try {
    ok = cv::imwrite(path, sheet);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path + ": cannot write the preview");
}

}  // namespace hg
