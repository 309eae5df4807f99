#include "overlay.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "h2rat/labels.h"
#include "report.h"

namespace h2rat_infer {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// 14x14 attention -> weight in [0, 1] at the frame's size, measured from the uniform level 1/196: a region at
// or below it gets nothing, the peak 1, but only when the map is really peaked (peak >= 5x uniform); a nearly
// flat map (an unsure model) stays faint. Cubic upsampling reads better than 32-pixel blocks.
cv::Mat attention_weight(const h2rat::Assessment& a, cv::Size size) {
  cv::Mat grid(h2rat::kGridSize, h2rat::kGridSize, CV_32F);
  for (int i = 0; i < h2rat::kNumRegions; ++i) grid.at<float>(i / h2rat::kGridSize, i % h2rat::kGridSize) = a.attention[i];
  double max = 0;
  cv::minMaxLoc(grid, nullptr, &max);
  const double uniform = 1.0 / h2rat::kNumRegions;
  grid = (grid - uniform) / std::max(max - uniform, 4 * uniform);
  cv::Mat weight;
  cv::resize(grid, weight, size, 0, 0, cv::INTER_CUBIC);
  return cv::max(cv::min(weight, 1.0), 0.0);
}

// A line of a box drawn inside it: pixels [x0, x1) x [y0, y1) of width t, clipped to the image.
void fill(cv::Mat& img, int x0, int y0, int x1, int y1, const cv::Scalar& colour) {
  const cv::Rect r = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() > 0) img(r).setTo(colour);
}
void box_inside(cv::Mat& img, const std::array<int, 4>& b, int t, const cv::Scalar& colour) {
  t = std::max(1, std::min({t, (b[2] - b[0]) / 2, (b[3] - b[1]) / 2}));
  fill(img, b[0], b[1], b[2], b[1] + t, colour);
  fill(img, b[0], b[3] - t, b[2], b[3], colour);
  fill(img, b[0], b[1], b[0] + t, b[3], colour);
  fill(img, b[2] - t, b[1], b[2], b[3], colour);
}
void box_outside(cv::Mat& img, const std::array<int, 4>& b, const cv::Scalar& colour) {
  box_inside(img, {b[0] - 1, b[1] - 1, b[2] + 1, b[3] + 1}, 1, colour);
}

// Words of `text` in lines no wider than `width` pixels at `scale`.
std::vector<std::string> wrap(const std::string& text, double scale, int thickness, int width) {
  std::vector<std::string> lines;
  std::string line, word;
  auto fits = [&](const std::string& t) {
    int base = 0;
    return cv::getTextSize(t, kFont, scale, thickness, &base).width <= width;
  };
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string joined = line.empty() ? word : line + " " + word;
    if (fits(joined) || line.empty()) {
      line = joined;
    } else {
      lines.push_back(line);
      line = word;
    }
    word.clear();
  };
  for (char ch : text) {
    if (ch == ' ' || ch == '\n') flush_word();
    else word += ch;
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

cv::Mat to_bgr8(const cv::Mat& frame) {
  cv::Mat m = frame;
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  else if (m.depth() == CV_32F) m.convertTo(m, CV_8U, 255.0);
  else if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  cv::Mat bgr;
  if (m.channels() == 1) cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  else bgr = m.clone();
  return bgr;
}

OverlayText overlay_text(const h2rat::Model& model, const h2rat::Assessment& a, const std::string& reminder) {
  OverlayText text;
  char answer[96];
  std::snprintf(answer, sizeof(answer), "%s %.2f", h2rat::type_name(a.type), a.probabilities[static_cast<int>(a.type)]);
  text.answer = answer;
  const std::string correction = correction_name(model, a), entity = attended_entity_name(model, a);
  if (!correction.empty()) text.correction = correction + (entity.empty() ? "" : " (about the " + entity + ")");
  text.reminder = reminder;
  return text;
}

cv::Mat render_overlay(const cv::Mat& frame, const h2rat::Assessment& a, const OverlayText& text) {
  const cv::Mat base = to_bgr8(frame);
  std::array<std::array<int, 4>, h2rat::kMaxFocus> boxes{};
  for (int i = 0; i < a.focus_count; ++i)
    boxes[i] = h2rat::region_box(a.focus[i].row, a.focus[i].col, base.cols, base.rows);
  const cv::Mat weight = attention_weight(a, base.size());
  cv::Mat u8, colour;
  weight.convertTo(u8, CV_8U, 255.0);
  cv::applyColorMap(u8, colour, cv::COLORMAP_JET);
  // A tint of at most 40 % where attention peaks: the hand or cup under it stays visible.
  cv::Mat pic(base.size(), CV_8UC3);
  for (int y = 0; y < base.rows; ++y) {
    const cv::Vec3b* b = base.ptr<cv::Vec3b>(y);
    const cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
    const float* w = weight.ptr<float>(y);
    cv::Vec3b* o = pic.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.cols; ++x) {
      const float alpha = 0.4f * w[x];
      for (int k = 0; k < 3; ++k) o[x][k] = cv::saturate_cast<uchar>((1 - alpha) * b[x][k] + alpha * c[x][k]);
    }
  }
  // The contour at half the peak: where the model looks, as a line that hides nothing.
  const int side = std::min(base.cols, base.rows);
  const int line = std::max(1, side / 300);
  cv::Mat half = weight >= 0.5f;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(half, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(pic, contours, -1, cv::Scalar(0, 220, 255), line, cv::LINE_AA);
  // Boxes inside their pixels (a box's line is on the box, never outside it), the top one last.
  const int thick = std::max(2, side / 180);
  for (int i = a.focus_count - 1; i >= 1; --i) box_inside(pic, boxes[i], 1, kNextBoxColour);
  if (a.focus_count > 0) {
    box_outside(pic, boxes[0], cv::Scalar(0, 0, 0));  // contrast on any background
    box_inside(pic, boxes[0], thick, kTopBoxColour);
  }

  // The margin below the frame: the canvas is at least 448 wide so the text stays legible on small frames.
  const int width = std::max(base.cols, 448);
  const double scale = std::clamp(width / 1100.0, 0.42, 0.9);
  const int tw = scale > 0.6 ? 2 : 1, pad = 8;
  int base_line = 0;
  const int line_h = cv::getTextSize("Ag", kFont, scale, tw, &base_line).height + base_line + 6;
  std::vector<std::pair<std::string, cv::Scalar>> lines;
  const cv::Scalar white(255, 255, 255), grey(190, 190, 190);
  for (const std::string& l : wrap(text.answer + (text.correction.empty() ? "" : "; correction: " + text.correction),
                                   scale, tw, width - 2 * pad))
    lines.emplace_back(l, white);
  for (const std::string& l : wrap("\"" + text.reminder + "\"", scale, tw, width - 2 * pad)) lines.emplace_back(l, grey);
  const int legend_rows = 2;
  const int margin = pad + static_cast<int>(lines.size() + legend_rows) * line_h + pad;
  cv::Mat out(base.rows + margin, width, CV_8UC3, cv::Scalar(30, 30, 30));
  pic.copyTo(out(cv::Rect(0, 0, base.cols, base.rows)));
  int y = base.rows + pad;
  for (const auto& [l, c] : lines) {
    cv::putText(out, l, cv::Point(pad, y + line_h - base_line - 4), kFont, scale, c, tw, cv::LINE_AA);
    y += line_h;
  }
  // Legend: what each mark means.
  const int sw = line_h - 8;
  auto swatch_text = [&](int& x, int yy, const std::string& label) {
    cv::putText(out, label, cv::Point(x + sw + 6, yy + line_h - base_line - 4), kFont, scale * 0.9, grey, 1, cv::LINE_AA);
    int b2 = 0;
    x += sw + 6 + cv::getTextSize(label, kFont, scale * 0.9, 1, &b2).width + 18;
  };
  int x = pad;
  const int sy = y + 4;
  cv::rectangle(out, cv::Rect(x, sy, sw, sw), kTopBoxColour, 2);
  char top[96] = "top region";
  if (a.focus_count > 0)
    std::snprintf(top, sizeof(top), "top region (row %d, col %d): x %d..%d, y %d..%d", a.focus[0].row, a.focus[0].col,
                  boxes[0][0], boxes[0][2], boxes[0][1], boxes[0][3]);
  swatch_text(x, y, top);
  cv::rectangle(out, cv::Rect(x, sy, sw, sw), kNextBoxColour, 1);
  swatch_text(x, y, "next 4");
  y += line_h;
  x = pad;
  for (int i = 0; i < 3 * sw; ++i) {  // the tint's colour scale, low to high
    cv::Mat one(1, 1, CV_8U, cv::Scalar(i * 255 / (3 * sw - 1))), c;
    cv::applyColorMap(one, c, cv::COLORMAP_JET);
    const cv::Vec3b v = c.at<cv::Vec3b>(0, 0);
    cv::line(out, cv::Point(x + i, y + 4), cv::Point(x + i, y + 4 + sw), cv::Scalar(v[0], v[1], v[2]));
  }
  x += 2 * sw;
  swatch_text(x, y, "layer-2 attention (tint);");
  cv::line(out, cv::Point(x, y + 4 + sw / 2), cv::Point(x + sw, y + 4 + sw / 2), cv::Scalar(0, 220, 255), 2);
  swatch_text(x, y, "half its peak");
  return out;
}

}  // namespace h2rat_infer
