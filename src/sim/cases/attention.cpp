#include "sim/cases/attention.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace h2rat::sim::cases {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool box_of(const cv::Mat& mask, NamedBox& box) {
  const cv::Rect r = cv::boundingRect(mask);
  if (r.area() == 0) return false;
  box.x0 = r.x, box.y0 = r.y, box.x1 = r.x + r.width, box.y1 = r.y + r.height;
  return true;
}

// The disc of a place as the camera sees it (a filled polygon of its projected rim).
cv::Mat disc_mask(const scene::Place& place, const render::Camera& camera, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  std::vector<cv::Point> poly;
  for (int k = 0; k < 48; ++k) {
    const double a = 2 * kPi * k / 48;
    const Eigen::Vector3d p = place.position + place.radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    const auto proj = camera.project(p);
    if (!proj) return mask;  // behind the camera: not drawn
    poly.emplace_back(static_cast<int>(std::lround(proj->pixel.x() * 16)), static_cast<int>(std::lround(proj->pixel.y() * 16)));
  }
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_8, 4);
  return mask;
}

}  // namespace

AttentionTruth attention_truth(const cv::Mat& ids, const render::Camera& camera, const World& world,
                               const AttentionTargets& targets) {
  if (ids.type() != CV_16UC1 || ids.rows != kFrameSize || ids.cols != kFrameSize)
    throw std::invalid_argument("attention truth needs the 448x448 CV_16UC1 id buffer");
  const auto& entities = world.entities();
  std::vector<unsigned char> is_arm(entities.size() + 1, 0), is_object(entities.size() + 1, 0);
  for (const Entity& e : entities) {
    is_arm[static_cast<size_t>(e.id)] = e.kind == EntityKind::arm_link;
    is_object[static_cast<size_t>(e.id)] = e.kind == EntityKind::object;
  }
  AttentionTruth truth;
  truth.mask = cv::Mat::zeros(ids.size(), CV_8UC1);
  for (const AttentionTarget& t : targets) {
    cv::Mat m = cv::Mat::zeros(ids.size(), CV_8UC1);
    if (t.place) {
      m = disc_mask(*t.place, camera, ids.size());
      for (int y = 0; y < ids.rows; ++y) {
        const auto* row = ids.ptr<unsigned short>(y);
        auto* out = m.ptr<unsigned char>(y);
        for (int x = 0; x < ids.cols; ++x) {
          if (row[x] < is_arm.size() && is_arm[row[x]]) out[x] = 0;  // the arm in front of the spot
        }
      }
    }
    std::vector<unsigned char> wanted(entities.size() + 1, 0);
    for (int id : t.entity_ids) {
      if (id > 0 && id < static_cast<int>(wanted.size())) wanted[static_cast<size_t>(id)] = 1;
    }
    for (int y = 0; y < ids.rows; ++y) {
      const auto* row = ids.ptr<unsigned short>(y);
      auto* out = m.ptr<unsigned char>(y);
      for (int x = 0; x < ids.cols; ++x) {
        if (row[x] < wanted.size() && wanted[row[x]]) out[x] = 255;
      }
    }
    NamedBox box{t.name};
    if (box_of(m, box)) truth.boxes.push_back(box);
    truth.mask |= m;
  }
  // Coverage per region, normalised to sum 1.
  const int cell = kFrameSize / kGrid;
  for (int r = 0; r < kGrid; ++r) {
    for (int c = 0; c < kGrid; ++c) {
      const int n = cv::countNonZero(truth.mask(cv::Rect(c * cell, r * cell, cell, cell)));
      truth.attention[static_cast<size_t>(r * kGrid + c)] = n / double(cell * cell);
      truth.target_pixels += n;
    }
  }
  double sum = 0;
  for (double v : truth.attention) sum += v;
  if (sum > 0) {
    for (double& v : truth.attention) v /= sum;
  }
  // Every visible object's box.
  std::vector<int> x0(entities.size() + 1, ids.cols), y0(entities.size() + 1, ids.rows), x1(entities.size() + 1, -1),
      y1(entities.size() + 1, -1);
  for (int y = 0; y < ids.rows; ++y) {
    const auto* row = ids.ptr<unsigned short>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const unsigned id = row[x];
      if (id == 0 || id >= is_object.size() || !is_object[id]) continue;
      x0[id] = std::min(x0[id], x), x1[id] = std::max(x1[id], x);
      y0[id] = std::min(y0[id], y), y1[id] = std::max(y1[id], y);
    }
  }
  for (const Entity& e : entities) {
    const auto i = static_cast<size_t>(e.id);
    if (x1[i] < 0) continue;
    truth.objects.push_back({e.name, x0[i], y0[i], x1[i] + 1, y1[i] + 1});
  }
  return truth;
}

nlohmann::json box_json(const NamedBox& b) { return {{"name", b.name}, {"box", {b.x0, b.y0, b.x1, b.y1}}}; }

}  // namespace h2rat::sim::cases
