#include "core/calib/board.h"

#include "core/base/numbers.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/base/atomic_file.h"

namespace fringe::calib {
namespace {

using base::Status;

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string p;
  while (std::getline(in, p, sep)) parts.push_back(p);
  return parts;
}

bool ParseMm(const std::string& s, double* mm) {
  std::string t = s;
  if (t.size() > 2 && t.substr(t.size() - 2) == "mm") t = t.substr(0, t.size() - 2);
  double v = 0;
  if (!base::ParseDouble(t, &v) || !(v > 0) || !std::isfinite(v)) return false;
  *mm = v;
  return true;
}

bool ParseSize(const std::string& s, int* cols, int* rows) {
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 || (x != 'x' && x != 'X')) return false;
  *cols = c;
  *rows = r;
  return true;
}

const std::vector<std::pair<std::string, int>>& Dictionaries() {
  static const std::vector<std::pair<std::string, int>> d = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},   {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250}, {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100}, {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},   {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250}, {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100}, {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  return d;
}

int DictionaryId(const std::string& name) {
  for (const auto& [n, id] : Dictionaries())
    if (n == name) return id;
  return -1;
}

cv::Ptr<cv::aruco::CharucoBoard> MakeCharuco(const BoardSpec& spec) {
  return cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.square_mm),
                                         static_cast<float>(spec.marker_mm),
                                         cv::aruco::getPredefinedDictionary(DictionaryId(spec.dictionary)));
}

cv::Mat To8Bit(const cv::Mat& image) {
  cv::Mat grey = image;
  if (grey.channels() == 3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
  if (grey.depth() == CV_8U) return grey;
  cv::Mat out;
  cv::normalize(grey, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  return out;
}

std::string SizeText(const BoardSpec& s) { return std::to_string(s.cols) + "x" + std::to_string(s.rows); }

}  // namespace

base::StatusOr<BoardSpec> BoardSpec::Parse(const std::string& text) {
  const auto parts = Split(text, ':');
  const std::string usage =
      "board '" + text + "': expected chessboard:COLSxROWS:SQUAREmm, circles:COLSxROWS:SPACINGmm or "
      "charuco:COLSxROWS:SQUAREmm:MARKERmm[:DICT]";
  if (parts.size() < 3) return Status::InvalidArgument(usage);
  BoardSpec s;
  if (parts[0] == "chessboard") s.type = BoardType::kChessboard;
  else if (parts[0] == "circles") s.type = BoardType::kCircles;
  else if (parts[0] == "charuco") s.type = BoardType::kCharuco;
  else return Status::InvalidArgument("board '" + text + "': unknown type '" + parts[0] + "'; " + usage);
  if (!ParseSize(parts[1], &s.cols, &s.rows))
    return Status::InvalidArgument("board '" + text + "': size '" + parts[1] + "' is not COLSxROWS");
  if (!ParseMm(parts[2], &s.square_mm))
    return Status::InvalidArgument("board '" + text + "': '" + parts[2] + "' is not a positive size in mm");
  if (s.type == BoardType::kCharuco) {
    if (parts.size() < 4 || !ParseMm(parts[3], &s.marker_mm))
      return Status::InvalidArgument("board '" + text + "': ChArUco needs a marker size, e.g. charuco:7x5:30mm:22mm");
    if (parts.size() >= 5) s.dictionary = parts[4];
    if (parts.size() > 5) return Status::InvalidArgument(usage);
  } else if (parts.size() > 3) {
    return Status::InvalidArgument(usage);
  }
  std::string why;
  if (!s.Check(&why)) return Status::InvalidArgument("board '" + text + "': " + why);
  return s;
}

std::string BoardSpec::ToString() const {
  auto mm = [](double v) {
    std::ostringstream o;
    o << v << "mm";
    return o.str();
  };
  switch (type) {
    case BoardType::kChessboard: return "chessboard:" + SizeText(*this) + ":" + mm(square_mm);
    case BoardType::kCircles: return "circles:" + SizeText(*this) + ":" + mm(square_mm);
    case BoardType::kCharuco:
      return "charuco:" + SizeText(*this) + ":" + mm(square_mm) + ":" + mm(marker_mm) + ":" + dictionary;
  }
  return "?";
}

bool BoardSpec::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  const int min = type == BoardType::kCharuco ? 3 : (type == BoardType::kCircles ? 2 : 3);
  if (cols < min || rows < min) return fail("at least " + std::to_string(min) + "x" + std::to_string(min) + " needed");
  if (cols > 200 || rows > 200) return fail("more than 200 points along a side");
  if (!(square_mm > 0)) return fail("square size must be positive");
  if (type == BoardType::kChessboard && cols == rows)
    return fail("a square chessboard (" + SizeText(*this) + ") is ambiguous under rotation; use e.g. " +
                std::to_string(cols) + "x" + std::to_string(rows - 1));
  if (type == BoardType::kCharuco) {
    if (!(marker_mm > 0 && marker_mm < square_mm)) return fail("marker size must be positive and below the square size");
    if (DictionaryId(dictionary) < 0) return fail("unknown dictionary '" + dictionary + "'");
    const int markers = (cols * rows + 1) / 2;
    const int capacity = std::stoi(dictionary.substr(dictionary.rfind('_') + 1) == "ORIGINAL"
                                       ? "1024"
                                       : dictionary.substr(dictionary.rfind('_') + 1));
    if (markers > capacity)
      return fail(std::to_string(markers) + " markers needed but " + dictionary + " has " + std::to_string(capacity));
  }
  return true;
}

int BoardSpec::PointCount() const {
  return type == BoardType::kCharuco ? (cols - 1) * (rows - 1) : cols * rows;
}

std::vector<Eigen::Vector3d> BoardSpec::ObjectPoints() const {
  std::vector<Eigen::Vector3d> p;
  p.reserve(PointCount());
  switch (type) {
    case BoardType::kChessboard:
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) p.emplace_back(c * square_mm, r * square_mm, 0);
      break;
    case BoardType::kCircles:  // OpenCV's asymmetric grid layout
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) p.emplace_back((2 * c + r % 2) * square_mm, r * square_mm, 0);
      break;
    case BoardType::kCharuco:  // OpenCV's chessboardCorners: inner corners, origin at the outer corner
      for (int r = 0; r < rows - 1; ++r)
        for (int c = 0; c < cols - 1; ++c) p.emplace_back((c + 1) * square_mm, (r + 1) * square_mm, 0);
      break;
  }
  return p;
}

Eigen::Vector2d BoardSpec::SizeMm() const {
  switch (type) {
    case BoardType::kChessboard: return {(cols + 1) * square_mm, (rows + 1) * square_mm};
    case BoardType::kCircles: return {(2 * cols) * square_mm, (rows + 1) * square_mm};
    case BoardType::kCharuco: return {cols * square_mm, rows * square_mm};
  }
  return {0, 0};
}

bool DetectionOptions::Check(std::string* why) const {
  if (subpixel_window < 1 || subpixel_window > 50) {
    if (why) *why = "subpixel_window: must be in [1, 50] px";
    return false;
  }
  if (min_charuco_corners < 4) {
    if (why) *why = "min_charuco_corners: at least 4 (a homography)";
    return false;
  }
  return true;
}

base::StatusOr<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& spec,
                                           const DetectionOptions& options) {
  std::string why;
  if (!spec.Check(&why)) return Status::InvalidArgument("board: " + why);
  if (!options.Check(&why)) return Status::InvalidArgument("detection options: " + why);
  if (image.empty()) return Status::BadInput("empty image");
  const cv::Mat grey = To8Bit(image);
  BoardDetection d;
  std::vector<cv::Point2f> corners;
  const cv::Size size(spec.cols, spec.rows);
  switch (spec.type) {
    case BoardType::kChessboard: {
      // The quick search first, the exhaustive one (about 3x slower; real captures with small,
      // dim boards need it) only when that fails.
      if (options.quick) {
        // OpenCV's classic detector with its fast check (a few ms), then the SB detector once
        // without its accuracy pass (bent or blurred boards the classic one misses).
        if (!cv::findChessboardCorners(grey, size, corners,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK) &&
            !cv::findChessboardCornersSB(grey, size, corners, cv::CALIB_CB_NORMALIZE_IMAGE))
          return Status::NoSignal("no " + SizeText(spec) + " chessboard found (quick search)");
        break;
      }
      // The SB detector's accuracy pass (about 5x its cost at 1280x1024) only when no refinement
      // follows: cornerSubPix below moves both starts to the same corners (within 0.002 px on
      // rendered boards).
      const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | (options.refine_corners ? 0 : cv::CALIB_CB_ACCURACY);
      if (!cv::findChessboardCornersSB(grey, size, corners, flags) &&
          !cv::findChessboardCornersSB(grey, size, corners, flags | cv::CALIB_CB_EXHAUSTIVE)) {
        // Tell a wrong board size from no board: look for any chessboard at least 3x3 large
        // (the quick search: only the count matters).
        std::vector<cv::Point2f> any;
        if (cv::findChessboardCornersSB(grey, cv::Size(3, 3), any, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_LARGER) &&
            static_cast<int>(any.size()) != spec.PointCount()) {
          return Status::NoSignal("found a chessboard with " + std::to_string(any.size()) +
                                  " inner corners, expected " + SizeText(spec) + " = " +
                                  std::to_string(spec.PointCount()) + " (another board size, or part of the board hidden?)");
        }
        return Status::NoSignal("no " + SizeText(spec) + " chessboard found");
      }
      if (options.refine_corners) {
        // The window stays inside one square: a third of the smallest corner spacing.
        double spacing = 1e9;
        for (int r = 0; r < spec.rows; ++r)
          for (int c = 0; c + 1 < spec.cols; ++c)
            spacing = std::min<double>(spacing, cv::norm(corners[r * spec.cols + c + 1] - corners[r * spec.cols + c]));
        const int win = std::max(2, std::min(options.subpixel_window, static_cast<int>(spacing / 3)));
        cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      }
      break;
    }
    case BoardType::kCircles: {
      if (!cv::findCirclesGrid(grey, size, corners, cv::CALIB_CB_ASYMMETRIC_GRID))
        return Status::NoSignal("no " + SizeText(spec) + " asymmetric circle grid found");
      break;
    }
    case BoardType::kCharuco: {
      auto board = MakeCharuco(spec);
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> marker_ids;
      cv::aruco::detectMarkers(grey, board->dictionary, marker_corners, marker_ids);
      if (marker_ids.empty()) return Status::NoSignal("no " + spec.dictionary + " markers found");
      std::vector<int> ids;
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids);
      if (static_cast<int>(ids.size()) < options.min_charuco_corners) {
        return Status::NoSignal("ChArUco " + SizeText(spec) + ": " + std::to_string(ids.size()) +
                                " corners found, at least " + std::to_string(options.min_charuco_corners) +
                                " needed (wrong board or dictionary?)");
      }
      d.ids = ids;
      if (options.refine_corners && corners.size() >= 2) {
        // OpenCV refines with a small fixed window; a window of a third of the square is steadier.
        double spacing = 1e9;
        for (size_t i = 1; i < corners.size(); ++i) spacing = std::min<double>(spacing, cv::norm(corners[i] - corners[i - 1]));
        const int win = std::max(2, std::min(options.subpixel_window, static_cast<int>(spacing / 3)));
        cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      }
      break;
    }
  }
  if (d.ids.empty()) {
    d.ids.resize(corners.size());
    for (size_t i = 0; i < corners.size(); ++i) d.ids[i] = static_cast<int>(i);
  }
  for (const auto& c : corners) d.image_points.emplace_back(c.x, c.y);
  return d;
}

cv::Mat DrawBoard(const BoardSpec& spec, double px_per_mm, double margin_mm, cv::Mat* board_from_pixel) {
  const Eigen::Vector2d size = spec.SizeMm();
  const int w = static_cast<int>(std::lround((size.x() + 2 * margin_mm) * px_per_mm));
  const int h = static_cast<int>(std::lround((size.y() + 2 * margin_mm) * px_per_mm));
  cv::Mat img(h, w, CV_8U, cv::Scalar(255));
  // Where the board frame's origin lies in the drawing (mm from the drawing's top-left).
  Eigen::Vector2d origin(margin_mm, margin_mm);
  if (spec.type == BoardType::kChessboard) origin += Eigen::Vector2d(spec.square_mm, spec.square_mm);
  if (spec.type == BoardType::kCircles) origin += Eigen::Vector2d(spec.square_mm, spec.square_mm);
  auto px = [&](double mm) { return static_cast<int>(std::lround(mm * px_per_mm)); };
  switch (spec.type) {
    case BoardType::kChessboard:
      for (int r = 0; r <= spec.rows; ++r)
        for (int c = 0; c <= spec.cols; ++c) {
          if ((r + c) % 2) continue;
          const double x0 = margin_mm + c * spec.square_mm, y0 = margin_mm + r * spec.square_mm;
          cv::rectangle(img, cv::Point(px(x0), px(y0)),
                        cv::Point(px(x0 + spec.square_mm) - 1, px(y0 + spec.square_mm) - 1), cv::Scalar(0),
                        cv::FILLED);
        }
      break;
    case BoardType::kCircles:
      for (const auto& p : spec.ObjectPoints()) {
        const int shift = 4;  // sub-pixel centres
        cv::circle(img, cv::Point(static_cast<int>((origin.x() + p.x()) * px_per_mm * 16 - 8),
                                  static_cast<int>((origin.y() + p.y()) * px_per_mm * 16 - 8)),
                   static_cast<int>(0.35 * spec.square_mm * px_per_mm * 16), cv::Scalar(0), cv::FILLED,
                   cv::LINE_AA, shift);
      }
      break;
    case BoardType::kCharuco: {
      cv::Mat inner;
      MakeCharuco(spec)->draw(cv::Size(px(size.x()), px(size.y())), inner, 0, 1);
      inner.copyTo(img(cv::Rect(px(margin_mm), px(margin_mm), inner.cols, inner.rows)));
      break;
    }
  }
  if (board_from_pixel) {
    // Pixel centre (i, j) covers [i, i+1) px: its centre is at (i + 0.5) / px_per_mm mm.
    *board_from_pixel = (cv::Mat_<double>(2, 3) << 1 / px_per_mm, 0, 0.5 / px_per_mm - origin.x(), 0,
                         1 / px_per_mm, 0.5 / px_per_mm - origin.y());
  }
  return img;
}

base::Status WriteBoardSvg(const BoardSpec& spec, double margin_mm, const std::string& path) {
  std::string why;
  if (!spec.Check(&why)) return Status::InvalidArgument("board: " + why);
  const Eigen::Vector2d size = spec.SizeMm() + Eigen::Vector2d::Constant(2 * margin_mm);
  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size.x() << "mm\" height=\"" << size.y()
      << "mm\" viewBox=\"0 0 " << size.x() << " " << size.y() << "\">\n"
      << "<!-- Fringe Studio board " << spec.ToString() << "; print at 100% (no scaling), check a square with a ruler -->\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (spec.type == BoardType::kChessboard) {
    for (int r = 0; r <= spec.rows; ++r)
      for (int c = 0; c <= spec.cols; ++c)
        if ((r + c) % 2 == 0)
          svg << "<rect x=\"" << margin_mm + c * spec.square_mm << "\" y=\"" << margin_mm + r * spec.square_mm
              << "\" width=\"" << spec.square_mm << "\" height=\"" << spec.square_mm << "\"/>\n";
  } else if (spec.type == BoardType::kCircles) {
    for (const auto& p : spec.ObjectPoints())
      svg << "<circle cx=\"" << margin_mm + spec.square_mm + p.x() << "\" cy=\"" << margin_mm + spec.square_mm + p.y()
          << "\" r=\"" << 0.35 * spec.square_mm << "\"/>\n";
  } else {
    // ChArUco: the markers' bits as squares, from OpenCV's own drawing at 10 px/mm.
    const double ppm = 10;
    cv::Mat inner;
    MakeCharuco(spec)->draw(cv::Size(static_cast<int>(spec.SizeMm().x() * ppm), static_cast<int>(spec.SizeMm().y() * ppm)),
                            inner, 0, 1);
    for (int y = 0; y < inner.rows; ++y)
      for (int x = 0; x < inner.cols; ++x)
        if (inner.at<uchar>(y, x) < 128) {
          int run = 1;
          while (x + run < inner.cols && inner.at<uchar>(y, x + run) < 128) ++run;
          svg << "<rect x=\"" << margin_mm + x / ppm << "\" y=\"" << margin_mm + y / ppm << "\" width=\"" << run / ppm
              << "\" height=\"" << 1 / ppm + 0.001 << "\"/>\n";
          x += run - 1;
        }
  }
  svg << "</svg>\n";
  const std::string text = svg.str();
  return base::WriteTextFileAtomically(path, text);
}

}  // namespace fringe::calib
