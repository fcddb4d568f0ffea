#include "validation/error_time_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "common/error.h"

namespace shellsound {
namespace {

// Tableau-like colours, distinguishable in print and for the common colour deficiencies.
const double kColours[][3] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                              {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50}};

void draw_marker(cairo_t* cr, int marker, double x, double y, double r) {
  cairo_new_path(cr);  // text leaves a current point that cairo_arc would join with a line
  switch (((marker % 4) + 4) % 4) {
    case 0: cairo_arc(cr, x, y, r, 0, 2 * M_PI); break;
    case 1: cairo_rectangle(cr, x - r, y - r, 2 * r, 2 * r); break;
    case 2:
      cairo_move_to(cr, x, y - 1.2 * r);
      cairo_line_to(cr, x + 1.1 * r, y + 0.8 * r);
      cairo_line_to(cr, x - 1.1 * r, y + 0.8 * r);
      cairo_close_path(cr);
      break;
    default:
      cairo_move_to(cr, x, y - 1.3 * r);
      cairo_line_to(cr, x + 1.1 * r, y);
      cairo_line_to(cr, x, y + 1.3 * r);
      cairo_line_to(cr, x - 1.1 * r, y);
      cairo_close_path(cr);
  }
}

void text_at(cairo_t* cr, const std::string& s, double x, double y, double align_x, double align_y) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - align_x * e.width - e.x_bearing, y - align_y * e.height - e.y_bearing);
  cairo_show_text(cr, s.c_str());
}

std::string decade_label(int d) {
  if (d == 0) return "1";
  if (d == 1) return "10";
  return "1e" + std::to_string(d);
}

}  // namespace

void write_error_time_png(const ErrorTimePlot& plot, const std::string& path, int width, int height) {
  std::vector<const ErrorTimePoint*> shown;
  for (const auto& p : plot.points)
    if (p.seconds > 0 && p.error > 0 && std::isfinite(p.seconds) && std::isfinite(p.error)) shown.push_back(&p);
  if (shown.empty())
    throw InputError("error-time plot " + path + ": no point with a positive, finite time and error",
                     "run at least one case that finishes");
  if (width < 300 || height < 200) throw InputError("error-time plot: " + std::to_string(width) + "x" +
                                                        std::to_string(height) + " pixels is too small",
                                                    "ask for at least 300x200");
  // Whole decades around the data.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto* p : shown) {
    x0 = std::min(x0, p->seconds), x1 = std::max(x1, p->seconds);
    y0 = std::min(y0, p->error), y1 = std::max(y1, p->error);
  }
  if (plot.target > 0) y0 = std::min(y0, plot.target), y1 = std::max(y1, plot.target);
  const int dx0 = int(std::floor(std::log10(x0))), dx1 = std::max(dx0 + 1, int(std::ceil(std::log10(x1))));
  const int dy0 = int(std::floor(std::log10(y0))), dy1 = std::max(dy0 + 1, int(std::ceil(std::log10(y1))));

  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  const double left = 80, right = width - 190.0, top = 50, bottom = height - 60.0;
  auto X = [&](double s) { return left + (std::log10(s) - dx0) / (dx1 - dx0) * (right - left); };
  auto Y = [&](double e) { return bottom - (std::log10(e) - dy0) / (dy1 - dy0) * (bottom - top); };

  // Grid and decade labels.
  cairo_set_font_size(cr, 12);
  cairo_set_line_width(cr, 1);
  for (int d = dx0; d <= dx1; ++d) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, X(std::pow(10.0, d)), top);
    cairo_line_to(cr, X(std::pow(10.0, d)), bottom);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, decade_label(d), X(std::pow(10.0, d)), bottom + 8, 0.5, 0);
  }
  for (int d = dy0; d <= dy1; ++d) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, Y(std::pow(10.0, d)));
    cairo_line_to(cr, right, Y(std::pow(10.0, d)));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, decade_label(d), left - 8, Y(std::pow(10.0, d)), 1, 0.5);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);
  if (plot.target > 0) {
    const double dash[] = {6, 4};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgb(cr, 0.6, 0.1, 0.1);
    cairo_move_to(cr, left, Y(plot.target));
    cairo_line_to(cr, right, Y(plot.target));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  // Labels.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 15);
  text_at(cr, plot.title, (left + right) / 2, 18, 0.5, 0);
  cairo_set_font_size(cr, 13);
  text_at(cr, plot.x_label, (left + right) / 2, height - 22.0, 0.5, 0);
  cairo_save(cr);
  cairo_translate(cr, 22, (top + bottom) / 2);
  cairo_rotate(cr, -M_PI / 2);
  text_at(cr, plot.y_label, 0, 0, 0.5, 0.5);
  cairo_restore(cr);

  // Points, series in order of first appearance.
  std::vector<std::string> series;
  std::map<std::string, int> colour_of;
  for (const auto* p : shown)
    if (!colour_of.count(p->series)) colour_of[p->series] = int(series.size()), series.push_back(p->series);
  for (const auto* p : shown) {
    const double* c = kColours[colour_of[p->series] % 8];
    draw_marker(cr, p->marker, X(p->seconds), Y(p->error), 5);
    cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.75);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, c[0] * 0.6, c[1] * 0.6, c[2] * 0.6);
    cairo_stroke(cr);
  }

  // Legend: series (colours), then markers.
  cairo_set_font_size(cr, 12);
  double ly = top + 10;
  for (size_t i = 0; i < series.size(); ++i, ly += 20) {
    const double* c = kColours[i % 8];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_rectangle(cr, right + 20, ly - 6, 12, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, series[i], right + 40, ly, 0, 0.5);
  }
  ly += 10;
  for (size_t i = 0; i < plot.marker_names.size(); ++i, ly += 20) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    draw_marker(cr, int(i), right + 26, ly, 5);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, plot.marker_names[i], right + 40, ly, 0, 0.5);
  }
  if (plot.target > 0) {
    ly += 10;
    char label[48];
    std::snprintf(label, sizeof label, "- - target %g", plot.target);
    cairo_set_source_rgb(cr, 0.6, 0.1, 0.1);
    text_at(cr, label, right + 20, ly, 0, 0.5);
  }
  if (shown.size() < plot.points.size()) {
    cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
    text_at(cr, std::to_string(plot.points.size() - shown.size()) + " case(s) without a time or error not shown",
            left, height - 8.0, 0, 1);
  }

  cairo_destroy(cr);
  const std::string tmp = path + ".tmp";
  const cairo_status_t status = cairo_surface_write_to_png(surface, tmp.c_str());
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw InputError("cannot write " + path + " (" + cairo_status_to_string(status) + ")",
                     "check that the report directory exists and is writable");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace shellsound
