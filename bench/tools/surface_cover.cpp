// Per camera: the share of the image where frame 0's depth differs between two datasets of the
// same rig (a scene and the same scene without one surface): the surface's coverage.
// Usage: surface_cover WITH_DIR WITHOUT_DIR CAMERAS
#include <opencv2/imgcodecs.hpp>
#include <cstdio>
#include <cstdlib>
int main(int argc, char** argv) {
  for (int c = 0; c < atoi(argv[3]); ++c) {
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/gt/cam_%02d/000000_depth.png", argv[1], c);
    snprintf(b, sizeof b, "%s/gt/cam_%02d/000000_depth.png", argv[2], c);
    cv::Mat da = cv::imread(a, cv::IMREAD_UNCHANGED), db = cv::imread(b, cv::IMREAD_UNCHANGED);
    int n = 0;
    for (int i = 0; i < da.rows * da.cols; ++i) n += da.ptr<uint16_t>()[i] != db.ptr<uint16_t>()[i];
    printf("cam %d: the curtain covers %.1f %% of the image\n", c, 100.0 * n / (da.rows * da.cols));
  }
}
