/* SPDX-License-Identifier: Apache-2.0 */
// acal-collect: a real recording (images + the robot's pose file) as a
// session: features found in every image, labelled the same way at every
// station, joined with the poses.  Images are decoded and the boards detected
// by OpenCV (imgcodecs, calib3d, aruco) and AprilTags by the AprilTag
// library; the dots of circle grids and of "dots" by activecal's own blob
// detector (lib/blob.c), as on the robot.
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagStandard41h12.h>
#include "acal/acal.h"
#include "common.h"
#include "poses.h"
}

static const char synopsis[] =
  "usage: acal-collect --features SPEC --poses FILE --pose-format F --units m|mm\n"
  "                    [--mount eye-in-hand|eye-to-hand] [-o SESSION] IMAGE...\n"
  "Find features in every image, label them the same way at every station and\n"
  "write a session (docs/formats.md): line k of the pose file is the robot's\n"
  "T_bg (base <- flange) when the k-th image was taken.  With --pose-format\n"
  "ic-yaml, cal_data.yaml pairs poses and images, and the images may be omitted.\n";
enum { OPT_FEATURES = 1, OPT_POSES, OPT_POSE_FORMAT, OPT_UNITS, OPT_MOUNT, OPT_INIT, OPT_TAG_CENTRES, OPT_GATE, OPT_SQUARE, OPT_SPACING,
       OPT_OUT, OPT_THREADS, OPT_SPEED };
static const tool_opt options[] = {
  {"features", "SPEC", OPT_FEATURES, "what to find (SPEC below)"},
  {"poses", "FILE", OPT_POSES, "the robot's pose file (ic-yaml: cal_data.yaml or its folder)"},
  {"pose-format", "F", OPT_POSE_FORMAT, POSE_FORMATS_HELP "\n(see acal-poses --help)"},
  {"units", "m|mm", OPT_UNITS, "unit of the pose file's positions (no default)"},
  {"mount", "M", OPT_MOUNT, "eye-in-hand (default: camera on the flange) or eye-to-hand\n(camera fixed, features on the flange)"},
  {"init", "RESULT", OPT_INIT,
   "dots: an earlier calibration of this cell (acal-calibrate -o:\ncamera, hand-eye, points_base); its points are projected with\n"
   "each image's pose and each takes the one dot near it"},
  {"tag-centres", NULL, OPT_TAG_CENTRES,
   "apriltag: also the tags' centres (the image of the centre by\nthe homography of the same four corners: no information of\n"
   "its own, and errors that repeat the corners')"},
  {"gate", "PX", OPT_GATE,
   "dots: how far a dot may lie from its prediction (default:\n0.4 x the closest spacing of the dots; with --init, of the\n"
   "usual spacing of the predictions, so a closer pair is refused)"},
  {"square-mm", "S", OPT_SQUARE,
   "chessboard, charuco: the square's side; the session then holds\nthe board as target 0 (point r*ROW + c at (c*S, r*S, 0) mm,\n"
   "ROW = COLS for a chessboard, COLS-1 for ChArUco) and its\npoints are no free points"},
  {"spacing-mm", "S", OPT_SPACING, "circlegrid: the dots' spacing; the grid as target 0 (point\nr*COLS + c at (c*S, r*S, 0) mm)"},
  {"o|out", "SESSION", OPT_OUT, "the session file (default: standard output)"},
  {"threads", "N", OPT_THREADS,
   "images detected at once (default: the processors online; dots:\n1, each image follows the previous); the output is the same"},
  {"speed", NULL, OPT_SPEED,
   "also print the images per second (decoding and detection,\nand the decoding alone as the baseline)"},
  TOOL_OPT_END};
static const char epilog[] =
  "SPEC, what to find:\n"
  "  chessboard:COLSxROWS    inner corners; id r*COLS + c; the square at ids\n"
  "                          0, 1, COLS, COLS+1 is black; a board that looks the\n"
  "                          same turned by 180 (or 90) degrees is labelled by the\n"
  "                          robot's rotations (camera and flange turn by the same\n"
  "                          angles), and a station where that cannot tell is dropped\n"
  "  charuco:COLSxROWS:DICT  squares (e.g. charuco:5x7:DICT_6X6_250); id = ChArUco\n"
  "                          corner id (r*(COLS-1) + c)\n"
  "  apriltag:FAMILY         tags anywhere in the cell (tag36h11, tag25h9, tag16h5,\n"
  "                          tagCircle21h7, tagStandard41h12): corner k = 0..3 of\n"
  "                          tag t is point 5*t + k (with --tag-centres, its centre\n"
  "                          is k = 4)\n"
  "  circlegrid:COLSxROWS    ROS-Industrial modified circle grid: the big dot is\n"
  "                          id (ROWS-1)*COLS (bottom left, ids read like a book);\n"
  "                          centres: ellipses fitted to the edge at 9 grey levels\n"
  "  dots                    unlabelled dark dots (activecal's blob detector): with\n"
  "                          --init, the ids of an earlier calibration's points,\n"
  "                          projected at each station; without, numbered in the\n"
  "                          first image and followed from image to image\n"
  "                          (consecutive images must be close).  A dot with two\n"
  "                          candidates in the gate, or one claimed by two points,\n"
  "                          is dropped by name; an image where most are not\n"
  "                          matched is dropped\n"
  "Images: PNG, JPEG, BMP, TIFF, PGM; 8 or 16 bit; colour is read as grey.\n"
  "Per image, what was found and dropped is printed to standard error.\n"
  "Exit status: 0 session written, 1 no usable station (nothing found),\n"
  "2 bad input (unreadable image, size or count mismatch, bad pose file, more\n"
  "stations, points or observations than the build's ACAL_MAX_* limits) or\n"
  "bad arguments.\n";

static const char *prog = "acal-collect";

struct Pt { int id; double u, v; };

// --features NAME:SPEC's geometry and name (what a detector's spec parser fills)
struct Spec { int cols = 0, rows = 0; std::string name; };

static int parse_size(const std::string &s, int *c, int *r) {
  char x;
  int n = 0;
  return sscanf(s.c_str(), "%d%c%d%n", c, &x, r, &n) == 3 && (x == 'x' || x == 'X') && n == (int)s.size() && *c >= 2 &&
         *r >= 2 && *c <= 200 && *r <= 200 ? 0 : -1;
}

// What one thread's detections work in: the blob detector's workspace and
// an AprilTag detector with its own family (adding a family to a detector
// writes the family's decode table).
struct Worker {
  acal_detect_work blob_work;
  acal_blob blob_buf[8192];
  apriltag_detector_t *td = nullptr;
  apriltag_family_t *fam = nullptr;
  void (*fam_destroy)(apriltag_family_t *) = nullptr;
  ~Worker() {
    if (td) apriltag_detector_destroy(td);
    if (fam) fam_destroy(fam);
  }
};

// ---- activecal's blob detector: the one place that sets it up ----
static int find_blobs(Worker &w, const cv::Mat &g, acal_centre_method centre, std::vector<acal_blob> &out, std::string &why) {
  acal_detect_work &blob_work = w.blob_work;
  acal_blob *blob_buf = w.blob_buf;
  acal_detect_options o;
  acal_detect_options_default(&o);
  o.centre = centre;
  acal_frame f = {g.data, g.cols, g.rows, (int)g.step, 0, 0};
  int n = 0;
  acal_detect_stats st;
  if (blob_work.abi != ACAL_ABI) acal_detect_work_init(&blob_work, ACAL_ABI);
  acal_status s = acal_detect(&f, &o, &blob_work, blob_buf, (int)(sizeof w.blob_buf / sizeof w.blob_buf[0]), &n, &st);
  if (s && s != ACAL_ERR_BLOB_LIMIT) { why = acal_strerror(s); return -1; }
  out.assign(blob_buf, blob_buf + n);
  return 0;
}

// ---- circle grid: the dots' centres, refined on the host ----
// The centre of the ellipse through the dot's edge at several grey levels
// between the dot and its background, averaged: on the small, foreshortened
// dots of a steep view one level's edge has few crossings and follows the
// shading, and the levels average both out (ic-10x10: the rms of a target-
// based calibration on these centres 0.165 px, 0.176 px on the detector's
// one-level ellipse centres, 0.174 px on OpenCV's SimpleBlobDetector's).
static bool conic_centre(const std::vector<cv::Point2d> &p, cv::Point2d &c) {
  cv::Point2d m(0, 0);
  for (auto &q : p) m += q;
  m *= 1.0 / (double)p.size();
  double s = 0;
  for (auto &q : p) s += (q - m).dot(q - m);
  s = std::sqrt(s / (double)p.size());
  if (!(s > 0)) return false;
  // A x^2 + B x y + C y^2 + D x + E y = 1, normalised coordinates
  cv::Matx<double, 5, 5> N = cv::Matx<double, 5, 5>::zeros();
  cv::Matx<double, 5, 1> r = cv::Matx<double, 5, 1>::zeros();
  for (auto &q : p) {
    double x = (q.x - m.x) / s, y = (q.y - m.y) / s;
    cv::Matx<double, 5, 1> a(x * x, x * y, y * y, x, y);
    N += a * a.t();
    r += a;
  }
  cv::Matx<double, 5, 1> k;
  if (!cv::solve(N, r, k, cv::DECOMP_CHOLESKY)) return false;
  double det = 4 * k(0) * k(2) - k(1) * k(1);
  if (!(det > 0)) return false;
  c.x = m.x + s * (k(1) * k(4) - 2 * k(2) * k(3)) / det;
  c.y = m.y + s * (k(1) * k(3) - 2 * k(0) * k(4)) / det;
  return true;
}

// nlev levels from lo to hi of the contrast; false (centre kept) where the
// window leaves the image or too few crossings fit.
static bool refine_dot(const cv::Mat &g, cv::Point2d c0, double rad, int nlev, double lo, double hi, cv::Point2d &out) {
  int x0 = (int)std::floor(c0.x - rad), y0 = (int)std::floor(c0.y - rad), x1 = (int)std::ceil(c0.x + rad),
      y1 = (int)std::ceil(c0.y + rad);
  if (x0 < 0 || y0 < 0 || x1 >= g.cols || y1 >= g.rows || rad < 2) return false;
  std::vector<double> ring, all;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      double p = g.at<uint8_t>(y, x), d = std::hypot(x - c0.x, y - c0.y);
      all.push_back(p);
      if (d > rad - 1.5) ring.push_back(p);
    }
  std::nth_element(ring.begin(), ring.begin() + ring.size() / 2, ring.end());
  double bg = ring[ring.size() / 2];
  std::sort(all.begin(), all.end());
  size_t nd = std::max<size_t>(3, all.size() / 16);
  double fg = 0;
  for (size_t k = 0; k < nd; k++) fg += all[k] / (double)nd;
  double C = bg - fg;
  if (!(C > 0)) return false;
  cv::Point2d sum(0, 0);
  int used = 0;
  std::vector<cv::Point2d> e;
  for (int l = 0; l < nlev; l++) {
    double t = fg + C * (nlev == 1 ? 0.5 : lo + (hi - lo) * l / (nlev - 1));
    e.clear();
    for (int y = y0; y <= y1; y++)
      for (int x = x0; x <= x1; x++) {
        double a = g.at<uint8_t>(y, x);
        for (int dir = 0; dir < 2; dir++) {
          int xb = x + (dir == 0), yb = y + (dir == 1);
          if (xb > x1 || yb > y1) continue;
          double b = g.at<uint8_t>(yb, xb);
          if ((a < t) == (b < t) || a == b) continue;
          double f = (a - t) / (a - b);
          cv::Point2d q(x + f * (xb - x), y + f * (yb - y));
          if (std::hypot(q.x - c0.x, q.y - c0.y) < rad - 0.5) e.push_back(q);
        }
      }
    cv::Point2d c;
    if (e.size() >= 8 && conic_centre(e, c)) { sum += c; used++; }
  }
  if (!used) return false;
  out = sum * (1.0 / used);
  return true;
}

// ---- circle grid (ROS-Industrial modified circle grid) ----
static int find_circlegrid(Worker &w, const Spec &sp, const cv::Mat &g, std::vector<Pt> &pts, std::string &why) {
  std::vector<acal_blob> b;
  // the ellipse centre: a grid's dots are large enough for the edge fit, and
  // it does not depend on the illumination across the dot
  if (find_blobs(w, g, ACAL_CENTRE_ELLIPSE, b, why)) return -1;
  std::vector<cv::Point2f> c;
  for (auto &x : b) c.emplace_back((float)x.u, (float)x.v);
  std::vector<cv::Point2f> grid;
  if (c.size() < (size_t)(sp.cols * sp.rows)) {
    why = std::to_string(c.size()) + " dots found, the grid has " + std::to_string(sp.cols * sp.rows);
    return -1;
  }
  // Specks and print (small blobs) can spoil the grid search: retry without
  // the blobs much smaller than the median.
  std::vector<double> area;
  for (auto &x : b) area.push_back(x.area);
  std::nth_element(area.begin(), area.begin() + area.size() / 2, area.end());
  double med = area[area.size() / 2];
  bool ok = false;
  for (double keep : {0.0, 0.3, 0.5}) {
    std::vector<cv::Point2f> cand;
    for (auto &x : b) if (x.area >= keep * med) cand.emplace_back((float)x.u, (float)x.v);
    if (cand.size() < (size_t)(sp.cols * sp.rows)) break;
    ok = cv::findCirclesGrid(cv::Mat(cand), cv::Size(sp.cols, sp.rows), grid, cv::CALIB_CB_SYMMETRIC_GRID, nullptr) &&
         grid.size() == (size_t)(sp.cols * sp.rows);
    if (ok) break;
  }
  if (!ok) {
    why = std::to_string(c.size()) + " dots found, but no " + std::to_string(sp.cols) + "x" + std::to_string(sp.rows) + " grid among them (a dot lost at the image border, or dots merged?)";
    return -1;
  }
  // Back from OpenCV's float copies to the blobs (double centres, areas).
  std::vector<int> bi(grid.size());
  for (size_t k = 0; k < grid.size(); k++) {
    double best = 1e30;
    for (size_t m = 0; m < b.size(); m++) {
      double d = std::hypot(b[m].u - grid[k].x, b[m].v - grid[k].y);
      if (d < best) { best = d; bi[k] = (int)m; }
    }
  }
  // OpenCV's order is row-major in its own (r, c); find the symmetry of the
  // grid that puts the big dot at the bottom left (r = ROWS-1, c = 0) with a
  // right-handed (unmirrored: the camera sees the printed side) order.
  int C = sp.cols, R = sp.rows;
  auto at = [&](int r, int cc) -> const acal_blob & { return b[bi[r * C + cc]]; };
  int corners[4][2] = {{0, 0}, {0, C - 1}, {R - 1, 0}, {R - 1, C - 1}};
  int big = 0;
  double areas[4];
  for (int k = 0; k < 4; k++) areas[k] = at(corners[k][0], corners[k][1]).area;
  for (int k = 1; k < 4; k++) if (areas[k] > areas[big]) big = k;
  double second = 0;
  for (int k = 0; k < 4; k++) if (k != big) second = std::max(second, areas[k]);
  if (areas[big] < 1.4 * second) {
    char m[160];
    snprintf(m, sizeof m, "no big origin dot at a grid corner (largest corner dot %.0f px, next %.0f px)", areas[big], second);
    why = m;
    return -1;
  }
  // Candidate maps (r', c') -> OpenCV (r, c): the 8 symmetries (4 if not square).
  struct Map { int rr, rc, cr, cc, r0, c0; };
  std::vector<Map> maps;
  for (int t = 0; t < 8; t++) {
    bool swap = t & 4;
    if (swap && R != C) continue;
    int sr = (t & 1) ? -1 : 1, sc = (t & 2) ? -1 : 1;
    Map m;
    if (!swap) m = {sr, 0, 0, sc, sr < 0 ? R - 1 : 0, sc < 0 ? C - 1 : 0};
    else m = {0, sc, sr, 0, sc < 0 ? R - 1 : 0, sr < 0 ? C - 1 : 0};
    maps.push_back(m);
  }
  for (const Map &m : maps) {
    auto src = [&](int r, int cc, int *orr, int *occ) { *orr = m.r0 + m.rr * r + m.rc * cc; *occ = m.c0 + m.cr * r + m.cc * cc; };
    int br, bc;
    src(R - 1, 0, &br, &bc);
    if (br != corners[big][0] || bc != corners[big][1]) continue;
    int r0, c0, r1, c1, r2, c2;
    src(0, 0, &r0, &c0); src(0, 1, &r1, &c1); src(1, 0, &r2, &c2);
    const acal_blob &p0 = at(r0, c0), &pc = at(r1, c1), &pr = at(r2, c2);
    double cross = (pc.u - p0.u) * (pr.v - p0.v) - (pc.v - p0.v) * (pr.u - p0.u);
    if (cross <= 0) continue; // mirrored
    pts.clear();
    for (int r = 0; r < R; r++)
      for (int cc = 0; cc < C; cc++) {
        int a, d;
        src(r, cc, &a, &d);
        pts.push_back({r * C + cc, (double)at(a, d).u, (double)at(a, d).v});
      }
    // the centres refined (refine_dot): the window holds the dot's edge (the
    // big one's too) and stops short of the neighbours' (about 0.75 spacing away)
    std::vector<Pt> q = pts;
    for (size_t k = 0; k < q.size(); k++) {
      double nn = 1e30;
      for (size_t m = 0; m < pts.size(); m++) if (m != k) nn = std::min(nn, std::hypot(pts[m].u - pts[k].u, pts[m].v - pts[k].v));
      int a, d;
      src(q[k].id / C, q[k].id % C, &a, &d);
      double rad = std::min(0.7 * nn, std::max(0.5 * nn, (double)at(a, d).a + 2));
      cv::Point2d c;
      if (refine_dot(g, cv::Point2d(q[k].u, q[k].v), rad, 9, 0.1, 0.9, c)) { q[k].u = c.x; q[k].v = c.y; }
    }
    pts = q;
    return 0;
  }
  why = "the grid's labelling could not be made right-handed with the big dot at the bottom left";
  return -1;
}

// ---- ChArUco (OpenCV 4.6 aruco contrib) ----
static int dict_by_name(const std::string &n) {
  static const std::map<std::string, int> d = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50}, {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250}, {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50}, {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250}, {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50}, {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250}, {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50}, {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250}, {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  auto it = d.find(n);
  return it == d.end() ? -1 : it->second;
}

struct Charuco {
  cv::Ptr<cv::aruco::Dictionary> dict;
  cv::Ptr<cv::aruco::CharucoBoard> board;
  cv::Ptr<cv::aruco::DetectorParameters> par;
};

static int find_charuco(const Spec &sp, const Charuco &ch, const cv::Mat &g, std::vector<Pt> &pts, std::string &why) {
  std::vector<std::vector<cv::Point2f>> mc, rej;
  std::vector<int> mid;
  cv::aruco::detectMarkers(g, ch.dict, mc, mid, ch.par, rej);
  if (mid.empty()) { why = "no " + sp.name + " marker found"; return -1; }
  // the board's layout finds the markers the first pass missed
  cv::aruco::refineDetectedMarkers(g, ch.board, mc, mid, rej);
  std::vector<cv::Point2f> cc;
  std::vector<int> cid;
  cv::aruco::interpolateCornersCharuco(mc, mid, g, ch.board, cc, cid);
  if (cid.empty()) { why = std::to_string(mid.size()) + " markers found, but no ChArUco corner between them"; return -1; }
  // OpenCV 4.6's interpolated corners lie 0.5 px right of and below the
  // saddle points (measured on a drawn board; cornerSubPix itself is exact):
  // refine them again, with a window of a quarter of the markers' side.
  double side = 0;
  for (auto &m : mc) side += cv::norm(m[0] - m[1]) / (double)mc.size();
  int w = std::max(2, std::min(10, (int)(side / 4)));
  cv::cornerSubPix(g, cc, cv::Size(w, w), cv::Size(-1, -1), cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
  for (size_t k = 0; k < cid.size(); k++) pts.push_back({cid[k], cc[k].x, cc[k].y});
  return 0;
}

// ---- chessboard ----
// cornerSubPix with a window of half the smallest corner spacing, at most 19x19 px
static void refine_corners(const Spec &sp, const cv::Mat &g, std::vector<cv::Point2f> &c) {
  double sp_min = 1e30;
  for (int r = 0; r < sp.rows; r++)
    for (int k = 0; k + 1 < sp.cols; k++) sp_min = std::min(sp_min, (double)cv::norm(c[r * sp.cols + k] - c[r * sp.cols + k + 1]));
  int w = std::max(2, std::min(9, (int)(sp_min / 2) - 1));
  cv::cornerSubPix(g, c, cv::Size(w, w), cv::Size(-1, -1), cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
}
// The corners in OpenCV's order.  First the classic detector with a global
// threshold on the image halved (above 1280 px wide), the corners refined by
// cornerSubPix at full resolution: 14 ms an image on a 1920x1200 24x17 board,
// and 0.025 px rms from the truth, where the sector-based detector with its
// accuracy flag takes 1.3 s and is 0.068 px off.  Where that fails (uneven
// light, small squares) the sector-based detector.  Not the classic one with
// the adaptive threshold: on a board cut by the image border it ran for
// minutes and failed.
static int find_chessboard(const Spec &sp, const cv::Mat &g, std::vector<cv::Point2f> &c, std::string &why) {
  cv::Size ps(sp.cols, sp.rows);
  bool half = g.cols >= 1280;
  cv::Mat small;
  if (half) cv::resize(g, small, cv::Size(g.cols / 2, g.rows / 2), 0, 0, cv::INTER_AREA);
  bool ok = cv::findChessboardCorners(half ? small : g, ps, c, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (ok) {
    if (half) // pixel centres at integers: pixel x of the half image covers 2x, 2x + 1
      for (auto &p : c) p = p * 2.f + cv::Point2f(0.5f, 0.5f);
    refine_corners(sp, g, c);
  } else ok = cv::findChessboardCornersSB(g, ps, c, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
  if (!ok) { why = "no " + std::to_string(sp.cols) + "x" + std::to_string(sp.rows) + " chessboard (inner corners) found"; return -1; }
  return 0;
}

// Labellings of a corner grid: (r, c) -> index into OpenCV's corners.
static int grid_src(int t, int R, int C, int r, int c) {
  // t: 0 identity, 1 turned 180, 2/3 turned +-90 (square grids only)
  switch (t) {
  case 0: return r * C + c;
  case 1: return (R - 1 - r) * C + (C - 1 - c);
  case 2: return c * C + (C - 1 - r);
  default: return (R - 1 - c) * C + r;
  }
}

// ---- AprilTag (the AprilTag library) ----
struct Family { const char *name; apriltag_family_t *(*create)(); void (*destroy)(apriltag_family_t *); };
static const Family families[] = {
  {"tag36h11", tag36h11_create, tag36h11_destroy}, {"tag25h9", tag25h9_create, tag25h9_destroy},
  {"tag16h5", tag16h5_create, tag16h5_destroy}, {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
  {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy}};

static int find_apriltags(apriltag_detector_t *td, const cv::Mat &g, bool centres, std::vector<Pt> &pts, std::string &why, int *ntags,
                          int *cut) {
  image_u8_t im = {g.cols, g.rows, (int32_t)g.step, g.data};
  zarray_t *det = apriltag_detector_detect(td, &im);
  *ntags = *cut = 0;
  for (int k = 0; k < zarray_size(det); k++) {
    apriltag_detection_t *d;
    zarray_get(det, k, &d);
    // a tag cut by the image border is still decoded, its corners extrapolated
    bool inside = true;
    for (int m = 0; m < 4; m++)
      inside &= d->p[m][0] >= 3 && d->p[m][1] >= 3 && d->p[m][0] <= g.cols - 3 && d->p[m][1] <= g.rows - 3;
    if (!inside) { (*cut)++; continue; }
    (*ntags)++;
    // The library's pixel centres are at +0.5 (pixel x covers [x, x+1]);
    // docs/formats.md puts them at integers.
    for (int m = 0; m < 4; m++) pts.push_back({5 * d->id + m, d->p[m][0] - 0.5, d->p[m][1] - 0.5});
    // The centre is the homography's image of the tag centre, fitted to the
    // same four corners: as a fifth point the calibration would take its
    // error, which repeats the corners', as independent (rendered cells:
    // the points' errors 1.47x those of exact projections with it, 1.0x
    // without), so only on request.
    if (centres) pts.push_back({5 * d->id + 4, d->c[0] - 0.5, d->c[1] - 0.5});
  }
  apriltag_detections_destroy(det);
  if (pts.empty()) { why = "no tag found"; return -1; }
  return 0;
}

// ---- images ----
static int load_grey(const std::string &path, cv::Mat &g, std::string &why) {
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception &e) { why = e.what(); return -1; }
  if (m.empty()) {
    FILE *f = fopen(path.c_str(), "rb");
    why = f ? "not an image OpenCV can read (PNG, JPEG, BMP, TIFF, PGM)" : std::string(strerror(errno));
    if (f) fclose(f);
    return -1;
  }
  if (m.depth() == CV_8U) { g = m; return 0; }
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  // 16 bit (often 10-12 significant bits): scale the used range to 8 bit
  m.convertTo(g, CV_8U, hi > 0 ? 255.0 / hi : 1.0);
  return 0;
}

// ---- the chessboard's ambiguous turns, by the robot's rotations ----
static double rot_angle(const cv::Matx33d &R) {
  double c = (cv::trace(R) - 1) / 2;
  return std::acos(std::max(-1.0, std::min(1.0, c)));
}

struct Station { int image; std::vector<Pt> pts; std::vector<cv::Point2f> raw; std::vector<int> cand; };

// For each station, pick among its candidate labellings the one whose camera
// rotation from the first station has the flange's rotation angle (hand-eye:
// A X = X B keeps the angle).  Camera poses by a planar calibration of the
// raw detections (each view has its own board pose, so the raw labels need
// not agree).  Returns the number of stations dropped.
static int resolve_turns(const Spec &sp, std::vector<Station> &st, const std::vector<tool_pose> &poses, cv::Size sz, bool verbose) {
  int R = sp.rows, C = sp.cols, dropped = 0;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  std::vector<cv::Point3f> board;
  for (int r = 0; r < R; r++)
    for (int c = 0; c < C; c++) board.emplace_back((float)c, (float)r, 0.f);
  for (auto &s : st) { obj.push_back(board); img.push_back(s.raw); }
  if (st.size() < 3) {
    for (auto &s : st) s.cand.resize(1);
    fprintf(stderr, "%s: warning: the board looks the same turned by 180 degrees and only %zu stations found it: "
            "the labelling cannot be checked by the robot's rotations; the first candidate is kept\n", prog, st.size());
    return 0;
  }
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(obj, img, sz, K, D, rv, tv);
  std::vector<cv::Matx33d> Rc(st.size());
  for (size_t k = 0; k < st.size(); k++) { cv::Mat Rm; cv::Rodrigues(rv[k], Rm); Rc[k] = cv::Matx33d(Rm); }
  // Board frame of labelling t relative to the raw one: a turn about its normal.
  auto turn = [&](int t) {
    double a = t == 0 ? 0 : t == 1 ? CV_PI : t == 2 ? CV_PI / 2 : -CV_PI / 2;
    return cv::Matx33d(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1);
  };
  // Station 0 keeps its first candidate (its own turn is a choice of the
  // board's origin); every other station's turn must give each decided
  // station's camera rotation the flange's angle.  Clear cases first: a
  // station decided joins the references of the others.
  std::vector<int> done(st.size(), 0);
  st[0].cand.resize(1);
  done[0] = 1;
  for (bool progress = true; progress;) {
    progress = false;
    for (size_t k = 1; k < st.size(); k++) {
      if (done[k]) continue;
      double best = 1e9, next = 1e9;
      int bt = -1;
      for (int t : st[k].cand) {
        double e = 0;
        int ne = 0;
        for (size_t m = 0; m < st.size(); m++) {
          if (!done[m] || m == k) continue;
          cv::Matx33d Gm(poses[st[m].image].R), Gk(poses[st[k].image].R);
          double flange = rot_angle(Gk.t() * Gm);
          e += std::fabs(rot_angle((Rc[k] * turn(t)) * (Rc[m] * turn(st[m].cand[0])).t()) - flange);
          ne++;
        }
        e /= ne;
        if (e < best) { next = best; best = e; bt = t; }
        else if (e < next) next = e;
      }
      if (st[k].cand.size() > 1 && !(best < 0.1 && next > 3 * best + 0.05)) continue;
      if (verbose) fprintf(stderr, "%s: image %d: turn %d by the robot's rotations (mismatch %.3f deg, other %.1f deg)\n", prog,
                           st[k].image, bt, best * 180 / CV_PI, next * 180 / CV_PI);
      st[k].cand.assign(1, bt);
      done[k] = 1;
      progress = true;
    }
  }
  for (size_t k = 1; k < st.size(); k++)
    if (!done[k]) {
      fprintf(stderr, "%s: image %d: dropped: the board looks the same turned, and the robot's rotations do not tell "
              "which way (camera and flange rotation angles agree for more than one labelling)\n", prog, st[k].image);
      st[k].cand.clear();
      dropped++;
    }
  return dropped;
}

// ---- dots: unlabelled, their ids from a prediction ----
// Each image's dots are matched to predicted positions by the library's
// relocation (acal_tracker_relocate, as acald finds its points again at a
// station): the one image shift that carries the most predictions onto
// exactly one blob each, a blob to one prediction only.  The predictions are
// the previous image's dots (tracking: consecutive images close) or, with
// --init, an earlier calibration's points projected with the station's pose.
struct Dots {
  double gate = 0;                        // --gate; 0: from the spacing
  const char *init = nullptr;             // --init RESULT.json
  bool to_hand = false;
  std::vector<std::array<acal_real, 3>> X; // --init: points seen from a reference station at the identity pose
  std::vector<cv::Point2d> prev;          // tracking: the tracks' last positions
};
static acal_result dots_init; // --init: camera and hand-eye

// --init: the result's points in the frame they are fixed in, carried into
// the camera frame of a reference station at the identity pose (the inverse
// of acal_point_user_frame), so that any recording's poses place them.
static int dots_read_init(Dots &d, bool to_hand) {
  tool_result_file info;
  if (tool_read_result_file(d.init, &dots_init, &info)) return -1;
  if ((info.mount == ACAL_MOUNT_EYE_TO_HAND) != to_hand) {
    fprintf(stderr, "%s: --init %s is an %s result, but --mount is %s\n", prog, d.init,
            to_hand ? "eye-in-hand" : "eye-to-hand", to_hand ? "eye-to-hand" : "eye-in-hand");
    return -1;
  }
  static acal_real Xu[ACAL_MAX_POINTS][3];
  int n = 0, rc = tool_read_result_user_points(d.init, Xu, ACAL_MAX_POINTS, &n);
  if (rc > 0)
    fprintf(stderr, "%s: --init %s: no %s: the points in the frame they are fixed in are needed to place them at "
            "another recording's stations (a result of acal-calibrate -o has them)\n", prog, d.init,
            to_hand ? "\"points\" with \"points_frame\": \"gripper\"" : "\"points_base\"");
  if (rc) return -1;
  if (n < 1 || n > ACAL_MAX_TRACKS) {
    fprintf(stderr, "%s: --init %s: %d points; this build follows 1..%d (ACAL_MAX_TRACKS)\n", prog, d.init, n, ACAL_MAX_TRACKS);
    return -1;
  }
  const acal_real *R = dots_init.R_cg, *t = dots_init.t_cg;
  for (int i = 0; i < n; i++) {
    std::array<acal_real, 3> x;
    for (int a = 0; a < 3; a++) // X_c = R^T (X_u - t)
      x[a] = R[a] * (Xu[i][0] - t[0]) + R[3 + a] * (Xu[i][1] - t[1]) + R[6 + a] * (Xu[i][2] - t[2]);
    d.X.push_back(x);
  }
  return 0;
}

// --init: where each point should be in the image of station pose P (NaN:
// behind the camera or far outside the image).
static std::vector<cv::Point2d> dots_predict(const Dots &d, const tool_pose &P, cv::Size sz, double margin) {
  acal_real I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, z[3] = {0, 0, 0}, R[9], t[3];
  for (int k = 0; k < 9; k++) R[k] = (acal_real)P.R[k];
  for (int k = 0; k < 3; k++) t[k] = (acal_real)P.t[k];
  if (d.to_hand) { // the dual poses inv(T_bg) (acal_mount)
    acal_real Ri[9], ti[3];
    acal_pose_invert(R, t, Ri, ti);
    memcpy(R, Ri, sizeof R);
    memcpy(t, ti, sizeof t);
  }
  acal_station_frame f;
  acal_station_frame_at(dots_init.R_cg, dots_init.t_cg, I, z, R, t, &f);
  std::vector<cv::Point2d> p;
  for (auto &x : d.X) {
    acal_real u, v;
    if (!std::isfinite((double)x[0]) || acal_project_pixel(&dots_init.camera, &f, x.data(), &u, &v) ||
        !(u >= -margin && v >= -margin && u <= sz.width - 1 + margin && v <= sz.height - 1 + margin))
      p.emplace_back(NAN, NAN);
    else p.emplace_back((double)u, (double)v);
  }
  return p;
}

// The closest spacing of the finite points (and which two), and the median
// distance to the nearest neighbour.
static double spacing(const std::vector<cv::Point2d> &p, int *a, int *b, double *median_nn) {
  double dmin = 1e30;
  std::vector<double> nn;
  for (size_t i = 0; i < p.size(); i++) {
    if (!std::isfinite(p[i].x)) continue;
    double best = 1e30;
    for (size_t j = 0; j < p.size(); j++) {
      if (j == i || !std::isfinite(p[j].x)) continue;
      double dd = cv::norm(p[i] - p[j]);
      best = std::min(best, dd);
      if (dd < dmin) { dmin = dd; *a = (int)i; *b = (int)j; }
    }
    if (best < 1e30) nn.push_back(best);
  }
  if (median_nn) {
    std::sort(nn.begin(), nn.end());
    *median_nn = nn.empty() ? 1e30 : nn[nn.size() / 2];
  }
  return dmin;
}

struct DotMatch { int ok = 0, lost = 0, amb = 0, inview = 0; double rms = 0; bool rival = false; };

// Match blobs b to the predictions ref (NaN: not sought); matched dots go to
// pts with the prediction's index as id.  Every refused match is printed,
// naming the image, the point and the distances, up to a few an image.
static DotMatch match_dots(const char *name, const std::vector<acal_blob> &b, const std::vector<cv::Point2d> &ref, double gate,
                           cv::Size sz, std::vector<Pt> &pts) {
  static acal_tracker trk;
  acal_tracker_init(&trk, nullptr, ACAL_ABI);
  trk.gate_px = (acal_real)gate;
  std::vector<acal_real> r(2 * ref.size());
  for (size_t i = 0; i < ref.size(); i++) {
    acal_tracker_add(&trk, &b[0], nullptr);
    r[2 * i] = (acal_real)ref[i].x;
    r[2 * i + 1] = (acal_real)ref[i].y;
  }
  acal_tracker_relocate(&trk, b.data(), (int)b.size(), (const acal_real(*)[2])r.data());
  DotMatch m;
  double su = 0, sv = 0;
  int sought = 0, nok = 0;
  for (size_t i = 0; i < ref.size(); i++)
    if (std::isfinite(ref[i].x) && trk.track[i].state == ACAL_TRACK_OK) {
      su += trk.track[i].blob.u - ref[i].x;
      sv += trk.track[i].blob.v - ref[i].y;
      nok++;
    }
  if (nok) { su /= nok; sv /= nok; }
  // Two discs closer than their size merge into one blob that can pass as a
  // disc: a dot that another prediction falls on (within its semi-major axis
  // plus the gate) may hold both points, and is no one's.
  std::vector<int> merged(ref.size(), -1);
  for (size_t i = 0; i < ref.size(); i++) {
    const acal_track &t = trk.track[i];
    if (!std::isfinite(ref[i].x) || t.state != ACAL_TRACK_OK) continue;
    for (size_t j = 0; j < ref.size() && merged[i] < 0; j++)
      if (j != i && std::isfinite(ref[j].x) && std::hypot(ref[j].x + su - t.blob.u, ref[j].y + sv - t.blob.v) < t.blob.a + gate)
        merged[i] = (int)j;
  }
  for (size_t i = 0; i < ref.size(); i++) {
    if (!std::isfinite(ref[i].x)) continue;
    sought++;
    const acal_track &t = trk.track[i];
    if (t.state == ACAL_TRACK_LOST) m.lost++;
    else if (t.state == ACAL_TRACK_AMBIGUOUS || merged[i] >= 0) m.amb++;
    else {
      pts.push_back({(int)i, (double)t.blob.u, (double)t.blob.v});
      m.ok++;
    }
  }
  for (auto &p : pts) m.rms += std::pow(p.u - ref[p.id].x - su, 2) + std::pow(p.v - ref[p.id].y - sv, 2);
  m.rms = m.ok ? std::sqrt(m.rms / m.ok) : 0;
  for (auto &q : ref) {
    double u = q.x + su, v = q.y + sv;
    m.inview += std::isfinite(u) && u >= 3 && v >= 3 && u <= sz.width - 4 && v <= sz.height - 4;
  }
  if (m.amb && !m.ok && m.amb == sought) { m.rival = true; return m; } // a second shift explains as many
  // why each ambiguous point was refused: its dots within the gate (at the shift found)
  auto within = [&](size_t i) {
    std::vector<std::pair<double, int>> w;
    for (size_t k = 0; k < b.size(); k++) {
      double dd = std::hypot(b[k].u - ref[i].x - su, b[k].v - ref[i].y - sv);
      if (dd <= gate) w.push_back({dd, (int)k});
    }
    std::sort(w.begin(), w.end());
    return w;
  };
  int told = 0;
  const int most = 6;
  for (size_t i = 0; i < ref.size(); i++) {
    if (!std::isfinite(ref[i].x) || (trk.track[i].state != ACAL_TRACK_AMBIGUOUS && merged[i] < 0)) continue;
    if (told++ >= most) continue;
    auto w = within(i);
    char msg[400];
    if (merged[i] >= 0) {
      const acal_blob &bl = trk.track[i].blob;
      int j = merged[i];
      snprintf(msg, sizeof msg, "its dot (%.1f px away, semi-axes %.1f x %.1f px) also covers point %d's prediction "
               "(%.1f px from the dot's centre): two discs merged into one blob", std::hypot(bl.u - ref[i].x - su, bl.v - ref[i].y - sv),
               (double)bl.a, (double)bl.b, j, std::hypot(ref[j].x + su - bl.u, ref[j].y + sv - bl.v));
    } else if (w.size() >= 2) {
      std::string at;
      for (size_t k = 0; k < w.size() && k < 4; k++) at += (k ? ", " : "") + cv::format("%.1f", w[k].first);
      snprintf(msg, sizeof msg, "%zu dots within the %.1f px gate of its prediction (at %s px)", w.size(), gate, at.c_str());
    } else if (w.size() == 1) {
      int other = -1;
      double od = 0;
      for (size_t j = 0; j < ref.size() && other < 0; j++)
        if (j != i && std::isfinite(ref[j].x))
          for (auto &x : within(j)) if (x.second == w[0].second) { other = (int)j; od = x.first; }
      if (other >= 0)
        snprintf(msg, sizeof msg, "its one dot within the %.1f px gate (%.1f px) is also within the gate of point %d's "
                 "prediction (%.1f px): two predictions share one dot", gate, w[0].first, other, od);
      else snprintf(msg, sizeof msg, "its dot within the %.1f px gate (%.1f px) was taken by another point", gate, w[0].first);
    } else snprintf(msg, sizeof msg, "no single dot within the %.1f px gate", gate);
    fprintf(stderr, "%s: %s: point %zu not matched: %s; not guessed\n", prog, name, i, msg);
  }
  if (told > most) fprintf(stderr, "%s: %s: and %d more ambiguous points not matched\n", prog, name, told - most);
  return m;
}

// One image of dots: 0 (s.pts filled, found says what), -1 dropped (why),
// 2 bad input (printed).
static int find_dots(Worker &w, Dots &d, const char *name, const cv::Mat &g, const tool_pose &pose, Station &s, std::string &found,
                     std::string &why) {
  std::vector<acal_blob> b;
  if (find_blobs(w, g, ACAL_CENTRE_WEIGHTED, b, why)) return -1;
  if (b.empty()) { why = "no dots found"; return -1; }
  cv::Size sz = g.size();
  std::vector<cv::Point2d> ref;
  double gate = d.gate;
  char m[400];
  int a = -1, c = -1;
  if (d.init) {
    ref = dots_predict(d, pose, sz, d.gate > 0 ? d.gate : 20);
    double med;
    spacing(ref, &a, &c, &med);
    int n = 0;
    for (auto &q : ref) n += std::isfinite(q.x);
    if (!n) { why = "no point of --init is predicted in this image"; return -1; }
    // below half the usual spacing: a pair closer than that is refused by name
    if (gate <= 0) gate = med < 1e30 ? 0.4 * med : 10;
  } else if (d.prev.empty()) {
    if (b.size() > ACAL_MAX_TRACKS) {
      why = std::to_string(b.size()) + " dots, more than this build follows (ACAL_MAX_TRACKS " + std::to_string(ACAL_MAX_TRACKS) + ")";
      return -1;
    }
    for (size_t k = 0; k < b.size(); k++) {
      s.pts.push_back({(int)k, (double)b[k].u, (double)b[k].v});
      d.prev.emplace_back((double)b[k].u, (double)b[k].v);
    }
    double dmin = spacing(d.prev, &a, &c, nullptr);
    if (d.gate > 0.5 * dmin) {
      fprintf(stderr, "%s: %s: --gate %.1f px is more than half the %.1f px between dots %d and %d: both would fall "
              "within one gate (give --gate below %.1f, or leave it out)\n", prog, name, d.gate, dmin, a, c, 0.5 * dmin);
      return 2;
    }
    found = std::to_string(b.size()) + " dots, numbered 0.." + std::to_string(b.size() - 1);
    return 0;
  } else {
    ref = d.prev;
    if (gate <= 0) gate = 0.4 * spacing(d.prev, &a, &c, nullptr);
  }
  DotMatch r = match_dots(name, b, ref, gate, sz, s.pts);
  // Close images, or a right prediction, carry (nearly) every dot in view
  // onto its blob (but for dots lost in a merge: the blobs found bound it);
  // a part of them carried onto blobs is chance.  So is a prediction whose
  // matches scatter over the gate (about 0.7 gate rms for chance) rather
  // than lying on it, after the common shift.
  int expect = std::min(r.inview, (int)b.size());
  bool scattered = d.init && r.rms > 0.3 * gate;
  if (r.ok == 0 || r.ok < 0.8 * expect || scattered) {
    s.pts.clear();
    int sought = (int)std::count_if(ref.begin(), ref.end(), [](const cv::Point2d &q) { return std::isfinite(q.x); });
    if (r.rival)
      snprintf(m, sizeof m, "%zu dots fit two different shifts of the %d predicted positions equally well (gate %.1f px): "
               "%s, not guessed", b.size(), sought, gate, d.init ? "the prediction of --init does not fit this image, or the "
               "dots repeat a pattern" : "the dots repeat a pattern, or the image is far from the previous one");
    else if (scattered)
      snprintf(m, sizeof m, "%zu dots, %d of the %d points predicted in view matched within %.1f px, but %.1f px rms "
               "from their predictions (more than 0.3 gate): the prediction of --init does not fit this image, not guessed "
               "(a result of another cell or camera, or a pose file that does not belong to these images?)",
               b.size(), r.ok, sought, gate, r.rms);
    else if (r.amb > r.lost && r.amb > r.ok)
      snprintf(m, sizeof m, "%zu dots, only %d of the %d %s matched, %d ambiguous: dots closer together than the %.1f px "
               "gate, not guessed (%s)", b.size(), r.ok, sought, d.init ? "points predicted in view" : "dots", r.amb, gate,
               d.gate > 0 ? "a smaller --gate?" : "a repeating pattern, or a prediction far off?");
    else
      snprintf(m, sizeof m, "%zu dots, only %d of the %d %s matched within %.1f px (%d lost, %d ambiguous): %s, not guessed (%s)",
               b.size(), r.ok, r.ok ? expect : sought, d.init ? "points predicted in view" : "still in view", gate, r.lost, r.amb,
               d.init ? "the prediction of --init does not fit this image" : "too far from the previous image to tell which dot is which",
               d.init ? "a result of another cell or camera, or a pose file that does not belong to these images?"
                      : "take images in between, give --init with an earlier calibration, or use a labelled target");
    why = m;
    return -1;
  }
  if (!d.init)
    for (auto &p : s.pts) d.prev[p.id] = cv::Point2d(p.u, p.v);
  snprintf(m, sizeof m, "%zu dots, %d %s; dropped: %d lost, %d ambiguous (gate %.1f px, %.2f px rms from the prediction)",
           b.size(), r.ok, d.init ? "matched to --init's points" : "followed", r.lost, r.amb, gate, r.rms);
  found = m;
  return 0;
}

// ---- the detectors: one table entry each ----
// What the detectors work with: the spec, the options that concern them and
// the chosen one's state.
struct Features {
  Spec sp;
  bool tag_centres = false;
  Dots dots;
  Charuco ch;
  const Family *family = nullptr;
};

static int parse_grid(const std::string &rest, Spec &sp) { return parse_size(rest, &sp.cols, &sp.rows); }
static int parse_charuco(const std::string &rest, Spec &sp) {
  size_t b = rest.find(':');
  if (b == std::string::npos) return -1;
  sp.name = rest.substr(b + 1);
  return parse_size(rest.substr(0, b), &sp.cols, &sp.rows);
}
static int parse_family(const std::string &rest, Spec &sp) {
  sp.name = rest;
  return rest.empty() ? -1 : 0;
}
static int parse_nothing(const std::string &rest, Spec &) { return rest.empty() ? 0 : -1; }

static int setup_charuco(Features &f) {
  const Spec &sp = f.sp;
  Charuco &ch = f.ch;
  int d = dict_by_name(sp.name);
  if (d < 0) { fprintf(stderr, "%s: unknown ArUco dictionary '%s' (e.g. DICT_6X6_250, DICT_4X4_50, DICT_ARUCO_ORIGINAL)\n", prog, sp.name.c_str()); return 2; }
  ch.dict = cv::aruco::getPredefinedDictionary(d);
  if ((sp.cols * sp.rows + 1) / 2 > ch.dict->bytesList.rows) {
    fprintf(stderr, "%s: a %dx%d ChArUco board needs %d markers, %s has %d\n", prog, sp.cols, sp.rows, (sp.cols * sp.rows) / 2,
            sp.name.c_str(), ch.dict->bytesList.rows);
    return 2;
  }
  // square and marker sizes do not matter for the image corners
  ch.board = cv::aruco::CharucoBoard::create(sp.cols, sp.rows, 1.0f, 0.5f, ch.dict);
  ch.par = cv::aruco::DetectorParameters::create();
  return 0;
}
static int setup_apriltag(Features &f) {
  for (const Family &fa : families) if (f.sp.name == fa.name) f.family = &fa;
  if (!f.family) {
    fprintf(stderr, "%s: unknown AprilTag family '%s' (tag36h11, tag25h9, tag16h5, tagCircle21h7, tagStandard41h12)\n", prog, f.sp.name.c_str());
    return 2;
  }
  return 0;
}
static int setup_dots(Features &f) {
  if (f.dots.init && dots_read_init(f.dots, f.dots.to_hand)) {
    fprintf(stderr, "%s: --init %s: not a usable calibration result (docs/formats.md)\n", prog, f.dots.init);
    return 2;
  }
  return 0;
}

// One image: 0 (s filled, found says what), -1 dropped (why), 2 bad input (printed).
static int image_circlegrid(Features &f, Worker &w, const char *, const cv::Mat &g, const tool_pose &, Station &s, std::string &found,
                            std::string &why) {
  if (find_circlegrid(w, f.sp, g, s.pts, why)) return -1;
  found = "circle grid, " + std::to_string(s.pts.size()) + " dots";
  return 0;
}
static int image_charuco(Features &f, Worker &, const char *, const cv::Mat &g, const tool_pose &, Station &s, std::string &found,
                         std::string &why) {
  if (find_charuco(f.sp, f.ch, g, s.pts, why)) return -1;
  found = std::to_string(s.pts.size()) + " of " + std::to_string((f.sp.cols - 1) * (f.sp.rows - 1)) + " ChArUco corners";
  return 0;
}
// The raw corners and their candidate labellings; the labels once all images
// are in (finish_chessboard).
static int image_chessboard(Features &f, Worker &, const char *, const cv::Mat &g, const tool_pose &, Station &s, std::string &found,
                            std::string &why) {
  const Spec &sp = f.sp;
  if (find_chessboard(sp, g, s.raw, why)) return -1;
  // right-handed (the camera sees the printed side): mirror OpenCV's order if needed
  int C = sp.cols;
  cv::Point2f a = s.raw[1] - s.raw[0], b = s.raw[C] - s.raw[0];
  if (a.x * b.y - a.y * b.x < 0)
    for (int r = 0; r < sp.rows; r++) std::reverse(s.raw.begin() + r * C, s.raw.begin() + (r + 1) * C);
  // candidate turns that keep the grid, then the square colours
  for (int t = 0; t < (sp.cols == sp.rows ? 4 : 2); t++) {
    auto P = [&](int r, int c) { return s.raw[grid_src(t, sp.rows, sp.cols, r, c)]; };
    cv::Point2f q0 = (P(0, 0) + P(0, 1) + P(1, 0) + P(1, 1)) * 0.25f, q1 = (P(0, 1) + P(0, 2) + P(1, 1) + P(1, 2)) * 0.25f;
    int x0 = cvRound(q0.x), y0 = cvRound(q0.y), x1 = cvRound(q1.x), y1 = cvRound(q1.y);
    bool inside = x0 >= 0 && y0 >= 0 && x1 >= 0 && y1 >= 0 && x0 < g.cols && x1 < g.cols && y0 < g.rows && y1 < g.rows;
    if (!inside || g.at<uint8_t>(y0, x0) < g.at<uint8_t>(y1, x1)) s.cand.push_back(t);
  }
  if (s.cand.empty()) { why = "the square colours fit no labelling (not a chessboard of this size?)"; return -1; }
  found = "chessboard, " + std::to_string(s.raw.size()) + " corners";
  return 0;
}
static void finish_chessboard(Features &f, std::vector<Station> &st, const std::vector<tool_pose> &poses, cv::Size size) {
  const Spec &sp = f.sp;
  if (st.empty()) return;
  bool ambiguous = false;
  for (auto &s : st) ambiguous |= s.cand.size() > 1;
  if (ambiguous) resolve_turns(sp, st, poses, size, false);
  for (auto &s : st)
    if (!s.cand.empty())
      for (int r = 0; r < sp.rows; r++)
        for (int c = 0; c < sp.cols; c++) {
          const cv::Point2f &p = s.raw[grid_src(s.cand[0], sp.rows, sp.cols, r, c)];
          s.pts.push_back({r * sp.cols + c, p.x, p.y});
        }
}
static int image_apriltag(Features &f, Worker &w, const char *, const cv::Mat &g, const tool_pose &, Station &s, std::string &found,
                          std::string &why) {
  int nt = 0, cut = 0;
  if (!w.td) {
    w.fam = f.family->create();
    w.fam_destroy = f.family->destroy;
    w.td = apriltag_detector_create();
    apriltag_detector_add_family(w.td, w.fam);
    w.td->quad_decimate = 1; // full resolution: corner accuracy over speed
    w.td->nthreads = 1;
  }
  if (find_apriltags(w.td, g, f.tag_centres, s.pts, why, &nt, &cut)) {
    if (cut) why += " (" + std::to_string(cut) + " cut by the image border)";
    return -1;
  }
  found = std::to_string(nt) + " " + f.sp.name + " tags" + (cut ? "; dropped " + std::to_string(cut) + " cut by the image border" : "");
  return 0;
}
static int image_dots(Features &f, Worker &w, const char *name, const cv::Mat &g, const tool_pose &pose, Station &s, std::string &found,
                      std::string &why) {
  return find_dots(w, f.dots, name, g, pose, s, found, why);
}

struct Detector {
  const char *name, *form;                           // "chessboard", and "chessboard:COLSxROWS" for messages
  int (*parse)(const std::string &rest, Spec &sp);    // the SPEC after "NAME:" ("" if none): 0, or -1
  int (*setup)(Features &f);                         // 0, or 2 with a message; may be null
  int (*image)(Features &f, Worker &w, const char *name, const cv::Mat &g, const tool_pose &pose, Station &s, std::string &found,
               std::string &why);                    // as image_circlegrid; any thread, its own w
  void (*finish)(Features &f, std::vector<Station> &st, const std::vector<tool_pose> &poses, cv::Size size); // may be null
  const char *none_found;                            // "... in none of the N images" (null: "the features (SPEC) were found")
  bool in_order;                                     // each image needs the previous one's result: one thread
  // the board as a target (null: no known layout): its name, the option that
  // gives its pitch, and the ids in a row (point r*row + c is at (c, r, 0) pitches)
  const char *target, *pitch_opt;
  int (*row)(const Spec &sp);
};
static int grid_row(const Spec &sp) { return sp.cols; }
static int charuco_row(const Spec &sp) { return sp.cols - 1; }
static const Detector detectors[] = {
  {"chessboard", "chessboard:COLSxROWS", parse_grid, nullptr, image_chessboard, finish_chessboard, nullptr, false, "chessboard", "square-mm", grid_row},
  {"charuco", "charuco:COLSxROWS:DICT", parse_charuco, setup_charuco, image_charuco, nullptr, nullptr, false, "charuco", "square-mm", charuco_row},
  {"apriltag", "apriltag:FAMILY", parse_family, setup_apriltag, image_apriltag, nullptr, nullptr, false, nullptr, nullptr, nullptr},
  {"circlegrid", "circlegrid:COLSxROWS", parse_grid, nullptr, image_circlegrid, nullptr, nullptr, false, "circles", "spacing-mm", grid_row},
  {"dots", "dots", parse_nothing, setup_dots, image_dots, nullptr, "dots were matched", true, nullptr, nullptr, nullptr},
};
static const size_t num_detectors = sizeof detectors / sizeof detectors[0];

// --features NAME[:SPEC]: its detector (sp filled), or null.
static const Detector *parse_features(const std::string &s, Spec &sp) {
  size_t a = s.find(':');
  std::string name = s.substr(0, a), rest = a == std::string::npos ? "" : s.substr(a + 1);
  for (const Detector &d : detectors)
    if (name == d.name) return d.parse(rest, sp) ? nullptr : &d;
  return nullptr;
}

int main(int argc, char **argv) {
  const char *spec_s = nullptr, *pose_path = nullptr, *fmt_s = nullptr, *units = nullptr, *out_path = nullptr;
  bool eye_to_hand = false, speed = false;
  double pitch = 0; // --square-mm or --spacing-mm
  const char *pitch_given = nullptr;
  int threads = 0;
  Features feat;
  std::vector<std::string> images;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP:
      printf("This build's limits: ACAL_MAX_STATIONS=%d, ACAL_MAX_POINTS=%d, ACAL_MAX_OBS=%ld.\n", ACAL_MAX_STATIONS, ACAL_MAX_POINTS,
             (long)ACAL_MAX_OBS);
      return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: images.push_back(v); break;
    case OPT_FEATURES: spec_s = v; break;
    case OPT_POSES: pose_path = v; break;
    case OPT_POSE_FORMAT: fmt_s = v; break;
    case OPT_UNITS: units = v; break;
    case OPT_MOUNT: eye_to_hand = tool_arg_mount(prog, args.given, v) == ACAL_MOUNT_EYE_TO_HAND; break;
    case OPT_INIT: feat.dots.init = v; break;
    case OPT_TAG_CENTRES: feat.tag_centres = true; break;
    case OPT_GATE: {
      char *e;
      feat.dots.gate = strtod(v, &e);
      if (*e || !(feat.dots.gate > 0 && feat.dots.gate < 1e4)) { fprintf(stderr, "%s: --gate expects a positive number of pixels, not '%s'\n", prog, v); return 2; }
      break;
    }
    case OPT_SQUARE:
    case OPT_SPACING:
      pitch = tool_arg_double(prog, args.given, v);
      pitch_given = id == OPT_SQUARE ? "square-mm" : "spacing-mm";
      if (!(pitch > 0 && pitch < 1e6)) { fprintf(stderr, "%s: --%s expects a positive number of millimetres, not '%s'\n", prog, pitch_given, v); return 2; }
      break;
    case OPT_OUT: out_path = v; break;
    case OPT_THREADS: threads = (int)tool_arg_long(prog, args.given, v, 1, 64); break;
    case OPT_SPEED: speed = true; break;
    }
  }
  if (!spec_s) { fprintf(stderr, "%s: --features is required (see --help)\n", prog); return 2; }
  const Detector *det = parse_features(spec_s, feat.sp);
  if (!det) {
    std::string forms;
    for (size_t k = 0; k < num_detectors; k++)
      forms += (k ? k + 1 < num_detectors ? ", " : " or " : "") + std::string(detectors[k].form);
    fprintf(stderr, "%s: --features '%s': expected %s (COLS, ROWS 2..200)\n", prog, spec_s, forms.c_str());
    return 2;
  }
  if (feat.tag_centres && det->image != image_apriltag) { fprintf(stderr, "%s: --tag-centres is for --features apriltag:FAMILY\n", prog); return 2; }
  if ((feat.dots.init || feat.dots.gate > 0) && det->image != image_dots) {
    fprintf(stderr, "%s: %s is for --features dots (the other features carry their own ids)\n", prog, feat.dots.init ? "--init" : "--gate");
    return 2;
  }
  if (pitch_given && (!det->pitch_opt || strcmp(det->pitch_opt, pitch_given))) {
    std::string for_whom;
    for (const Detector &d : detectors)
      if (d.pitch_opt && !strcmp(d.pitch_opt, pitch_given)) for_whom += (for_whom.empty() ? "" : ", ") + std::string(d.form);
    fprintf(stderr, "%s: --%s is for --features %s\n", prog, pitch_given, for_whom.c_str());
    return 2;
  }
  feat.dots.to_hand = eye_to_hand;
  pose_format fmt;
  double mm;
  if (!pose_path || !fmt_s) { fprintf(stderr, "%s: --poses FILE and --pose-format F are required (see --help)\n", prog); return 2; }
  if (pose_format_parse(fmt_s, &fmt)) { fprintf(stderr, "%s: --pose-format expects %s, not '%s'\n", prog, POSE_FORMATS_HELP, fmt_s); return 2; }
  if (!units) { fprintf(stderr, "%s: --units m or --units mm is required: the pose file does not say which\n", prog); return 2; }
  if (pose_units_parse(units, &mm)) { fprintf(stderr, "%s: --units expects m or mm, not '%s'\n", prog, units); return 2; }
  if (det->setup && det->setup(feat)) return 2;

  tool_pose *pp = nullptr;
  int np = pose_read(pose_path, fmt, mm, &pp);
  if (np < 0) return 2;
  std::vector<tool_pose> poses(pp, pp + np);
  if (images.empty()) {
    for (int k = 0; k < np; k++) {
      if (!pp[k].image) {
        fprintf(stderr, "%s: no images given%s\n", prog, fmt == POSE_IC_YAML ? " and cal_data.yaml names none" : " (see --help)");
        return 2;
      }
      images.push_back(pp[k].image);
    }
  }
  if ((int)images.size() != np) {
    fprintf(stderr, "%s: %zu images but %d poses in %s: line k of the pose file must belong to the k-th image\n", prog,
            images.size(), np, pose_path);
    return 2;
  }
  pose_check_units(stderr, prog, pp, np, units);

  // detect: workers take the images in turn; the results are reported and
  // kept in image order, as one thread would
  if (det->in_order) threads = 1;
  else if (threads == 0) threads = (int)std::max(1u, std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, (int)images.size()));
  if (threads > 1) cv::setNumThreads(1); // the images are the parallel work
  struct Image { bool done = false; int rc = 0, unreadable = 0; std::string found, why; cv::Size size; Station s; };
  std::vector<Image> res(images.size());
  std::vector<Station> st;
  cv::Size size(0, 0);
  int bad = 0, stop = 0;
  size_t next_image = 0, next_report = 0;
  double decode_s = 0, detect_s = 0;
  std::mutex mu;
  // under mu: the finished images up to the first unfinished one
  auto report = [&]() {
    for (; next_report < res.size() && res[next_report].done && !stop; next_report++) {
      Image &r = res[next_report];
      const char *name = images[next_report].c_str();
      if (r.unreadable) { fprintf(stderr, "%s: %s: unreadable: %s\n", prog, name, r.why.c_str()); bad = 1; continue; }
      if (size.width == 0) size = r.size;
      else if (r.size != size) {
        fprintf(stderr, "%s: %s: %dx%d, but the first image is %dx%d: one camera, one image size\n", prog, name, r.size.width,
                r.size.height, size.width, size.height);
        bad = 1;
        continue;
      }
      if (r.rc == 2) { stop = 1; break; }
      if (r.rc) fprintf(stderr, "%s: %s: dropped: %s\n", prog, name, r.why.c_str());
      else {
        fprintf(stderr, "%s: %s: %s\n", prog, name, r.found.c_str());
        st.push_back(std::move(r.s));
      }
      r = Image(); // the station is kept in st; free the rest
      r.done = true;
    }
  };
  auto work = [&]() {
    std::unique_ptr<Worker> w(new Worker());
    for (;;) {
      size_t k;
      {
        std::lock_guard<std::mutex> l(mu);
        if (stop || next_image == images.size()) return;
        k = next_image++;
      }
      Image r;
      cv::Mat g;
      auto d0 = std::chrono::steady_clock::now();
      r.unreadable = load_grey(images[k], g, r.why);
      auto d1 = std::chrono::steady_clock::now();
      if (!r.unreadable) {
        r.size = g.size();
        r.s.image = (int)k;
        r.rc = det->image(feat, *w, images[k].c_str(), g, poses[k], r.s, r.found, r.why);
      }
      auto d2 = std::chrono::steady_clock::now();
      std::lock_guard<std::mutex> l(mu);
      decode_s += std::chrono::duration<double>(d1 - d0).count();
      detect_s += std::chrono::duration<double>(d2 - d1).count();
      r.done = true;
      res[k] = std::move(r);
      report();
    }
  };
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; k++) pool.emplace_back(work);
  work();
  for (auto &t : pool) t.join();
  if (stop) return 2;
  if (bad) return 2;
  if (speed) {
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // the decoding as the baseline of the same run: a ratio, not a time, compares machines
    fprintf(stderr, "%s: %zu images (%dx%d) in %.2f s, %d thread%s: %.2f images/s (decoding and detection, %s); decoding alone "
            "%.2f images/s a thread: detection takes %.1fx the decoding\n", prog, images.size(), size.width, size.height, sec,
            threads, threads > 1 ? "s" : "", (double)images.size() / sec, spec_s, (double)images.size() / decode_s, detect_s / decode_s);
  }
  if (det->finish) det->finish(feat, st, poses, size);
  std::vector<Station> used;
  int max_id = 0;
  for (auto &s : st)
    if (!s.pts.empty()) {
      used.push_back(s);
      for (auto &p : s.pts) max_id = std::max(max_id, p.id);
    }
  if (used.empty()) {
    std::string what = det->none_found ? det->none_found : std::string("the features (") + spec_s + ") were found";
    fprintf(stderr, "%s: %s in none of the %zu images: no usable station\n", prog, what.c_str(), images.size());
    return 1;
  }
  // a session beyond the build's limits would not load: say so before writing it
  size_t num_obs = 0;
  for (auto &s : used) num_obs += s.pts.size();
  if (used.size() > ACAL_MAX_STATIONS) {
    fprintf(stderr, "%s: %zu images with features, more stations than this build's ACAL_MAX_STATIONS (%d): fewer images, "
            "or rebuild with -DACAL_MAX_STATIONS=%zu\n", prog, used.size(), ACAL_MAX_STATIONS, used.size());
    return 2;
  }
  if (max_id >= ACAL_MAX_POINTS) {
    fprintf(stderr, "%s: point id %d is beyond this build's ACAL_MAX_POINTS (%d): fewer or lower-numbered tags, "
            "or rebuild with -DACAL_MAX_POINTS=%d\n", prog, max_id, ACAL_MAX_POINTS, max_id + 1);
    return 2;
  }
  if (num_obs > (size_t)ACAL_MAX_OBS) {
    fprintf(stderr, "%s: %zu observations, more than this build's ACAL_MAX_OBS (%ld): fewer images, or rebuild with "
            "-DACAL_MAX_OBS=%zu\n", prog, num_obs, (long)ACAL_MAX_OBS, num_obs);
    return 2;
  }
  FILE *f = out_path ? fopen(out_path, "w") : stdout;
  if (!f) { fprintf(stderr, "%s: %s: %s\n", prog, out_path, strerror(errno)); return 2; }
  fprintf(f, "acal-session 1\n# acal-collect --features %s, poses %s (%s, %s)\n", spec_s, pose_path, fmt_s, units);
  for (size_t j = 0; j < used.size(); j++) fprintf(f, "# station %zu: %s\n", j, images[used[j].image].c_str());
  fprintf(f, "image %d %d\n", size.width, size.height);
  if (eye_to_hand) fprintf(f, "mount eye-to-hand\n");
  if (pitch_given) { // the board: each point id of the session at its place on it
    std::vector<bool> seen(max_id + 1);
    for (auto &s : used) for (auto &p : s.pts) seen[p.id] = true;
    int row = det->row(feat.sp);
    fprintf(f, "target 0 %s\n", det->target);
    for (int i = 0; i <= max_id; i++)
      if (seen[i]) fprintf(f, "tpoint 0 %d %.9g %.9g 0\n", i, i % row * pitch, i / row * pitch);
  }
  for (size_t j = 0; j < used.size(); j++) pose_write_line(f, (int)j, &poses[used[j].image]);
  for (size_t j = 0; j < used.size(); j++) {
    auto pts = used[j].pts;
    std::sort(pts.begin(), pts.end(), [](const Pt &a, const Pt &b) { return a.id < b.id; });
    for (auto &p : pts) fprintf(f, "obs %zu %d %.4f %.4f\n", j, p.id, p.u, p.v);
  }
  if (out_path && fclose(f)) { fprintf(stderr, "%s: %s: %s\n", prog, out_path, strerror(errno)); return 2; }
  fprintf(stderr, "%s: %zu of %zu images used as stations\n", prog, used.size(), images.size());
  pose_free(pp, np);
  return 0;
}
