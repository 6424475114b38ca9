// Drawing with Cairo. Colours follow the paper: walls and known polygons black, unknown
// obstacles grey until sensed, objects cyan, informative waypoints green.
#include "rimp/viz/viz.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>

namespace rimp::viz {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTitleBand = 28.0;

struct Rgb {
  double r, g, b;
};
constexpr Rgb kBlack{0.0, 0.0, 0.0};
constexpr Rgb kGrey{0.62, 0.62, 0.62};
constexpr Rgb kCyan{0.0, 0.75, 0.85};
constexpr Rgb kGreen{0.1, 0.65, 0.15};
constexpr Rgb kOrange{1.0, 0.55, 0.0};
constexpr Rgb kRed{0.85, 0.1, 0.1};
constexpr Rgb kBlue{0.15, 0.35, 0.85};
constexpr Rgb kPurple{0.55, 0.2, 0.7};

void colour(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

Rgb activityColour(Activity a) {
  switch (a) {
    case Activity::Grasp: return kBlue;
    case Activity::Release: return kPurple;
    case Activity::Idle: break;
  }
  return Rgb{0.45, 0.45, 0.45};
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size = 12.0, bool bold = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}
void centredText(cairo_t* cr, double x, double y, const std::string& s, double size = 12.0) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - e.width / 2 - e.x_bearing, y - e.height / 2 - e.y_bearing);
  cairo_show_text(cr, s.c_str());
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

void polygonPath(cairo_t* cr, const MapFrame& f, const Polygon& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i == 0) cairo_move_to(cr, f.px(p[i].x()), f.py(p[i].y()));
    else cairo_line_to(cr, f.px(p[i].x()), f.py(p[i].y()));
  }
  cairo_close_path(cr);
}

void disk(cairo_t* cr, const MapFrame& f, Vec2 c, double r) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, f.px(c.x()), f.py(c.y()), r * f.scale, 0, 2 * kPi);
}

/// The 2-sigma ellipse of N(mean, covariance): semi-axes 2 sqrt(lambda_i) along the eigenvectors.
bool ellipse(cairo_t* cr, const MapFrame& f, Vec2 mean, const Eigen::Matrix2d& cov) {
  if (!cov.allFinite() || !mean.allFinite()) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (cov + cov.transpose()));
  const Eigen::Vector2d l = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector2d v = es.eigenvectors().col(1);
  const double a = 2.0 * std::sqrt(l(1)) * f.scale;
  const double b = 2.0 * std::sqrt(l(0)) * f.scale;
  cairo_save(cr);
  cairo_translate(cr, f.px(mean.x()), f.py(mean.y()));
  cairo_rotate(cr, -std::atan2(v.y(), v.x()));  // image y points down
  cairo_scale(cr, std::max(a, 0.5), std::max(b, 0.5));
  cairo_new_sub_path(cr);
  cairo_arc(cr, 0, 0, 1, 0, 2 * kPi);
  cairo_restore(cr);
  return true;
}

void cross(cairo_t* cr, double x, double y, double s) {
  cairo_move_to(cr, x - s, y - s);
  cairo_line_to(cr, x + s, y + s);
  cairo_move_to(cr, x - s, y + s);
  cairo_line_to(cr, x + s, y - s);
}

std::string shortReason(const std::string& reason) {
  if (reason == "PLAN_UNCERTAINTY") return "det Sigma";
  if (reason == "PLAN_MEAN_DEVIATION") return "mu dev.";
  if (reason == "PLAN_WAYPOINT_IN_OBSTACLE") return "w in obst.";
  if (reason == "PLAN_FIX_MODE") return "Fix";
  if (reason == "PLAN_STALLED") return "stalled";
  return reason;
}

/// Latest belief of each object at time t (the prior when none was recorded yet).
std::map<int, BeliefSample> beliefsAt(const scenario::Knowledge& k, const RunRecord& run, double t) {
  std::map<int, BeliefSample> out;
  for (const auto& o : k.objects) {
    BeliefSample b;
    b.object_id = o.id;
    b.mean = o.mean;
    b.covariance = o.covariance;
    b.det = o.covariance.determinant();
    b.t = -1.0;
    out[o.id] = b;
  }
  for (const auto& b : run.beliefs) {
    if (b.t > t) break;
    out[b.object_id] = b;
  }
  return out;
}

void drawMap(cairo_t* cr, const MapFrame& f, const scenario::ScenarioWithTruth& s, const RunRecord& run,
             const std::map<std::string, double>& sensed, double t, const std::string& title) {
  const auto& k = s.knowledge;
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_save(cr);
  cairo_rectangle(cr, 0, f.top, f.width, f.height - f.top);
  cairo_clip(cr);

  // Regions: light fill, labelled at the centroid.
  for (const auto& r : k.regions) {
    polygonPath(cr, f, r.polygon);
    colour(cr, kOrange, 0.18);
    cairo_fill_preserve(cr);
    colour(cr, kOrange, 0.8);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    // Labelled just inside the top edge, so an object released at the centroid does not hide it.
    const Vec2 c = r.centroid();
    const double top_y = geometry::boundingBox(r.polygon).second.y();
    colour(cr, kBlack);
    centredText(cr, f.px(c.x()), f.py(top_y) + 11, r.name, 13.0);
  }

  // Workspace boundary (as written: a non-convex room's outline, not its hull) and known
  // polygons: black. The pockets the loader added outside the outline stay blank.
  colour(cr, kBlack);
  cairo_set_line_width(cr, 3.0);
  polygonPath(cr, f, k.workspace.outline.size() >= 3 ? k.workspace.outline : k.workspace.boundary);
  cairo_stroke(cr);
  for (const auto& p : k.workspace.known) {
    if (p.notch) continue;
    polygonPath(cr, f, p.vertices);
    cairo_fill(cr);
  }
  // Unknown obstacles and recognizable polygons: grey until sensed, black after.
  auto shade = [&](const std::string& name) {
    const auto it = sensed.find(name);
    colour(cr, it != sensed.end() && it->second <= t ? kBlack : kGrey);
  };
  for (const auto& o : s.truth.unknown_obstacles) {
    shade(o.name);
    if (o.is_disk) disk(cr, f, o.disk.center, o.disk.radius);
    else polygonPath(cr, f, o.polygon);
    cairo_fill(cr);
  }
  for (const auto& p : s.truth.recognizable) {
    shade(p.name);
    polygonPath(cr, f, p.vertices);
    cairo_fill(cr);
  }

  // Objects' true positions: cyan disks, numbered. A grasped object rides at the front of the
  // robot and stays where it was released; its initial position is then kept as a faint outline.
  for (const auto& [id, initial] : s.truth.object_positions) {
    const auto* o = k.object(id);
    const double radius = o != nullptr ? o->radius : 0.2;
    Vec2 pos = initial;
    for (const auto& p : run.path) {
      if (p.t > t) break;
      if (p.held_object == id && p.position.allFinite())
        pos = p.position + (k.robot.radius + radius) * Vec2(std::cos(p.psi), std::sin(p.psi));
    }
    if ((pos - initial).norm() > 1e-6) {
      disk(cr, f, initial, radius);
      colour(cr, kCyan, 0.8);
      cairo_set_line_width(cr, 1.0);
      const double d[] = {3.0, 3.0};
      cairo_set_dash(cr, d, 2, 0);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    disk(cr, f, pos, radius);
    colour(cr, kCyan);
    cairo_fill_preserve(cr);
    colour(cr, kBlack);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    centredText(cr, f.px(pos.x()), f.py(pos.y()), std::to_string(id), 11.0);
  }

  // Informative waypoints of every plan so far (older ones faded) and x*.
  const Plan* latest = nullptr;
  for (const auto& p : run.plans)
    if (p.t <= t && p.found && !p.waypoints.empty()) latest = &p;
  for (const auto& p : run.plans) {
    if (p.t > t || !p.found || p.waypoints.empty()) continue;
    const double alpha = &p == latest ? 1.0 : 0.35;
    colour(cr, kGreen, alpha);
    cairo_set_line_width(cr, 1.2);
    const double dash[] = {4.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0);
    for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
      const auto& w = p.waypoints[i];
      if (i == 0) cairo_move_to(cr, f.px(w.x()), f.py(w.y()));
      else cairo_line_to(cr, f.px(w.x()), f.py(w.y()));
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    for (const auto& w : p.waypoints) {
      cairo_new_sub_path(cr);
      cairo_arc(cr, f.px(w.x()), f.py(w.y()), 3.5, 0, 2 * kPi);
    }
    cairo_fill(cr);
    cairo_set_line_width(cr, 2.5);
    cross(cr, f.px(p.grasp_point.x()), f.py(p.grasp_point.y()), 6.0);
    cairo_stroke(cr);
    if (&p == latest) {
      text(cr, f.px(p.grasp_point.x()) + 7, f.py(p.grasp_point.y()) - 7, "x*", 12.0, true);
    }
  }

  // Beliefs: the prior dashed, the belief at each plan request thin, the current one bold.
  cairo_set_line_width(cr, 1.0);
  const double dash[] = {5.0, 4.0};
  for (const auto& o : k.objects) {
    cairo_set_dash(cr, dash, 2, 0);
    colour(cr, kRed, 0.6);
    ellipse(cr, f, o.mean, o.covariance);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  for (const auto& r : run.requests) {
    if (r.t > t) continue;
    const auto b = beliefsAt(k, run, r.t);
    const auto it = b.find(r.object_id);
    if (it == b.end() || it->second.t < 0) continue;
    colour(cr, kRed, 0.35);
    ellipse(cr, f, it->second.mean, it->second.covariance);
    cairo_stroke(cr);
  }
  for (const auto& [id, b] : beliefsAt(k, run, t)) {
    if (b.held) continue;
    colour(cr, kRed, 0.9);
    cairo_set_line_width(cr, 2.0);
    if (ellipse(cr, f, b.mean, b.covariance)) cairo_stroke(cr);
    cross(cr, f.px(b.mean.x()), f.py(b.mean.y()), 3.0);
    cairo_stroke(cr);
  }

  // Robot path up to t, coloured by the action being executed: one polyline per stretch of the
  // same action, points closer than half a pixel merged (keeps the SVG small).
  const PathPoint* last = nullptr;
  cairo_set_line_width(cr, 2.5);
  bool open = false;
  Activity open_activity = Activity::Idle;
  Vec2 drawn(std::nan(""), std::nan(""));
  auto flush = [&] {
    if (open) {
      colour(cr, activityColour(open_activity));
      cairo_stroke(cr);
    }
    open = false;
  };
  for (const auto& p : run.path) {
    if (p.t > t) break;
    if (!p.position.allFinite()) continue;
    const Vec2 q(f.px(p.position.x()), f.py(p.position.y()));
    if (open && p.activity != open_activity) {
      flush();
      // Continue from the last point so stretches join without a gap.
      cairo_move_to(cr, drawn.x(), drawn.y());
      open = true;
      open_activity = p.activity;
    }
    if (!open) {
      if (drawn.allFinite()) cairo_move_to(cr, drawn.x(), drawn.y());
      else cairo_move_to(cr, q.x(), q.y());
      open = true;
      open_activity = p.activity;
    }
    if (!drawn.allFinite() || (q - drawn).norm() >= 0.5 || &p == &run.path.back()) {
      cairo_line_to(cr, q.x(), q.y());
      drawn = q;
    }
    last = &p;
  }
  flush();
  if (last == nullptr && !run.path.empty() && run.path.front().t <= t) last = &run.path.front();
  const Vec2 robot = last != nullptr ? last->position : k.robot.initial_pose.position;
  const double psi = last != nullptr ? last->psi : k.robot.initial_pose.psi;
  if (robot.allFinite()) {
    // Sensing range (orange, as in Fig. 1) and the robot's disk with its heading.
    const double dash2[] = {6.0, 4.0};
    cairo_set_dash(cr, dash2, 2, 0);
    colour(cr, kOrange, 0.7);
    cairo_set_line_width(cr, 1.0);
    disk(cr, f, robot, k.sensor.range);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    disk(cr, f, robot, k.robot.radius);
    colour(cr, kOrange, 0.9);
    cairo_fill_preserve(cr);
    colour(cr, kBlack);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
    cairo_move_to(cr, f.px(robot.x()), f.py(robot.y()));
    cairo_line_to(cr, f.px(robot.x() + k.robot.radius * std::cos(psi)),
                  f.py(robot.y() + k.robot.radius * std::sin(psi)));
    cairo_stroke(cr);
  }

  // Replans: red marker where the robot asked, with the reason.
  int n_replans = 0;
  std::vector<Vec2> labels;  // replans asked from about the same place get stacked labels
  int n_fix = 0;
  for (const auto& r : run.requests) {
    if (r.t > t || !(r.isReplan() || r.isFixMode()) || !r.start.allFinite()) continue;
    const bool fix = r.isFixMode();
    fix ? ++n_fix : ++n_replans;
    colour(cr, fix ? kOrange : kRed);
    cairo_set_line_width(cr, 2.5);
    cross(cr, f.px(r.start.x()), f.py(r.start.y()), 7.0);
    cairo_stroke(cr);
    Vec2 at(f.px(r.start.x()) + 8, f.py(r.start.y()) + 14);
    for (bool moved = true; moved;) {
      moved = false;
      for (const auto& l : labels) {
        if (std::abs(l.x() - at.x()) < 110 && std::abs(l.y() - at.y()) < 12) {
          at.y() = l.y() + 12;
          moved = true;
        }
      }
    }
    const std::string label = fix ? "Fix mode plan " + std::to_string(n_fix) + ": object " + std::to_string(r.object_id)
                                  : "replan " + std::to_string(n_replans) + ": " + shortReason(r.reason);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 10.0);
    cairo_text_extents_t e;
    cairo_text_extents(cr, label.c_str(), &e);
    // Near the right edge the label goes to the marker's left instead of off the picture.
    if (at.x() + e.x_advance > f.width - 4.0) at.x() = f.px(r.start.x()) - 8.0 - e.x_advance;
    labels.push_back(at);
    text(cr, at.x(), at.y(), label, 10.0);
  }

  cairo_restore(cr);  // the clip
  // Title band and legend.
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, 0, 0, f.width, f.top);
  cairo_fill(cr);
  colour(cr, kBlack);
  double x = f.width - 310.0;
  // A long title (scenario, time, action, phase) gets a smaller font rather than running into
  // the legend.
  double size = 13.0;
  for (; size > 8.0; size -= 0.5) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, title.c_str(), &e);
    if (8.0 + e.x_advance + 12.0 <= x) break;
  }
  text(cr, 8, 19, title, size, true);
  for (const auto& [label, c] : std::vector<std::pair<std::string, Rgb>>{
           {"grasp", kBlue}, {"release", kPurple}, {"idle", activityColour(Activity::Idle)}, {"waypoints", kGreen}}) {
    colour(cr, c);
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, x, 15);
    cairo_line_to(cr, x + 16, 15);
    cairo_stroke(cr);
    colour(cr, kBlack);
    text(cr, x + 20, 19, label, 11.0);
    x += label == "waypoints" ? 0.0 : 72.0;
  }
}

void checkSurface(cairo_surface_t* s, const std::string& path) {
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(s));
    cairo_surface_destroy(s);
    throw VizError(path + ": cannot draw: " + why);
  }
}

void writePng(cairo_surface_t* s, const std::string& path) {
  const auto status = cairo_surface_write_to_png(s, path.c_str());
  if (status != CAIRO_STATUS_SUCCESS) {
    throw VizError(path + ": cannot write the PNG: " + cairo_status_to_string(status));
  }
}

/// A time plot frame: axes, ticks, labels; returns world-to-pixel maps through the lambdas.
struct PlotFrame {
  double w, h, left{78}, right{20}, top{36}, bottom{44};
  double t0{0.0}, t1{1.0}, y0{0.0}, y1{1.0};
  bool log_y{false};
  double px(double t) const { return left + (t - t0) / (t1 - t0) * (w - left - right); }
  double py(double y) const {
    const double v = log_y ? std::log10(y) : y;
    return h - bottom - (v - y0) / (y1 - y0) * (h - top - bottom);
  }
};

void drawAxes(cairo_t* cr, const PlotFrame& p, const std::string& title, const std::string& ylabel) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  colour(cr, kBlack);
  text(cr, 8, 20, title, 13.0, true);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, p.left, p.top, p.w - p.left - p.right, p.h - p.top - p.bottom);
  cairo_stroke(cr);
  // Time ticks: about eight, at a round step.
  const double span = p.t1 - p.t0;
  const double raw = span / 8.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  for (double t = std::ceil(p.t0 / step) * step; t <= p.t1 + 1e-9; t += step) {
    cairo_move_to(cr, p.px(t), p.h - p.bottom);
    cairo_line_to(cr, p.px(t), p.h - p.bottom + 4);
    cairo_stroke(cr);
    centredText(cr, p.px(t), p.h - p.bottom + 14, fmt(t), 10.0);
  }
  centredText(cr, (p.left + p.w - p.right) / 2, p.h - 10, "sim time t [s]", 11.0);
  // Y ticks: decades on a log axis, five steps otherwise.
  colour(cr, Rgb{0.85, 0.85, 0.85});
  std::vector<std::pair<double, std::string>> ticks;
  if (p.log_y) {
    for (int e = static_cast<int>(std::ceil(p.y0)); e <= static_cast<int>(std::floor(p.y1)); ++e)
      ticks.emplace_back(std::pow(10.0, e), "1e" + std::to_string(e));
  } else {
    for (int i = 0; i <= 5; ++i) {
      const double v = p.y0 + (p.y1 - p.y0) * i / 5.0;
      ticks.emplace_back(v, fmt(v, 2));
    }
  }
  for (const auto& [v, label] : ticks) {
    colour(cr, Rgb{0.88, 0.88, 0.88});
    cairo_move_to(cr, p.left, p.py(v));
    cairo_line_to(cr, p.w - p.right, p.py(v));
    cairo_stroke(cr);
    colour(cr, kBlack);
    cairo_text_extents_t e;
    cairo_set_font_size(cr, 10.0);
    cairo_text_extents(cr, label.c_str(), &e);
    text(cr, p.left - 6 - e.x_advance, p.py(v) + 4, label, 10.0);
  }
  cairo_save(cr);
  cairo_translate(cr, 16, (p.top + p.h - p.bottom) / 2 + 40);
  cairo_rotate(cr, -kPi / 2);
  text(cr, 0, 0, ylabel, 11.0);
  cairo_restore(cr);
}

void drawReplanLines(cairo_t* cr, const PlotFrame& p, const RunRecord& run) {
  int n = 0;
  for (const auto& r : run.requests) {
    if (!r.isReplan()) continue;
    ++n;
    colour(cr, kRed, 0.8);
    const double dash[] = {4.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, 1.0);
    cairo_move_to(cr, p.px(r.t), p.top);
    cairo_line_to(cr, p.px(r.t), p.h - p.bottom);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    text(cr, p.px(r.t) + 3, p.top + 12 + 12 * ((n - 1) % 3), "replan " + std::to_string(n) + ": " + shortReason(r.reason), 9.0);
  }
}

// Object series avoid green, which marks the plans' offline predictions.
const Rgb kSeries[] = {kBlue, kOrange, kPurple, Rgb{0.55, 0.35, 0.15}, Rgb{0.1, 0.55, 0.6}};

/// det Sigma_i(t) on a log axis, with eps (the localization threshold) and the replans.
void plotDetSigma(const scenario::ScenarioWithTruth& s, const RunRecord& run, const std::string& path) {
  const double eps = s.knowledge.thresholds.eps;
  double lo = eps, hi = eps;
  for (const auto& o : s.knowledge.objects) hi = std::max(hi, o.covariance.determinant());
  for (const auto& b : run.beliefs)
    if (std::isfinite(b.det) && b.det > 0) lo = std::min(lo, b.det), hi = std::max(hi, b.det);
  PlotFrame p{800, 400};
  p.t0 = 0.0;
  p.t1 = std::max(run.t_end, 1.0);
  p.y0 = std::floor(std::log10(lo)) - 0.2;
  p.y1 = std::ceil(std::log10(hi)) + 0.2;
  p.log_y = true;
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 800, 400);
  checkSurface(surf, path);
  cairo_t* cr = cairo_create(surf);
  drawAxes(cr, p, "det Sigma_i,online over time (log scale)", "det Sigma_i [m^4]");
  colour(cr, kRed);
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, p.left, p.py(eps));
  cairo_line_to(cr, p.w - p.right, p.py(eps));
  cairo_stroke(cr);
  text(cr, p.w - p.right - 90, p.py(eps) - 4, "eps = " + fmt(eps), 10.0);
  drawReplanLines(cr, p, run);
  int series = 0;
  for (const auto& o : s.knowledge.objects) {
    const Rgb c = kSeries[series++ % 5];
    colour(cr, c);
    cairo_set_line_width(cr, 2.0);
    bool started = false;
    double prev = o.covariance.determinant();
    cairo_move_to(cr, p.px(0.0), p.py(prev));
    started = true;
    for (const auto& b : run.beliefs) {
      if (b.object_id != o.id || !std::isfinite(b.det) || b.det <= 0) continue;
      // Step plot: the belief holds until the next update.
      cairo_line_to(cr, p.px(b.t), p.py(prev));
      cairo_line_to(cr, p.px(b.t), p.py(b.det));
      prev = b.det;
    }
    if (started) {
      cairo_line_to(cr, p.px(p.t1), p.py(prev));
      cairo_stroke(cr);
    }
    // Offline predictions det Sigma_offline(k) of each plan, at the plan's time, as ticks.
    for (const auto& plan : run.plans) {
      if (plan.object_id != o.id || plan.det_sigma_offline.empty()) continue;
      const double d = plan.det_sigma_offline.back();
      if (!(std::isfinite(d) && d > 0)) continue;
      colour(cr, kGreen);
      cairo_new_sub_path(cr);
      cairo_arc(cr, p.px(plan.t), p.py(std::max(d, std::pow(10.0, p.y0))), 3.5, 0, 2 * kPi);
      cairo_fill(cr);
    }
    colour(cr, c);
    text(cr, p.left + 8 + 90 * (series - 1), p.h - p.bottom - 8, "object " + std::to_string(o.id), 11.0);
  }
  colour(cr, kGreen);
  text(cr, p.left + 8 + 90 * series, p.h - p.bottom - 8, "o det Sigma_offline(F) of a plan", 11.0);
  cairo_destroy(cr);
  writePng(surf, path);
  cairo_surface_destroy(surf);
}

/// |mu_online - mu_offline| of the object being localized, against the active plan's
/// mu_offline (= its prior mean, paper Remark 3), with eps_mu.
void plotMuDeviation(const scenario::ScenarioWithTruth& s, const RunRecord& run, const std::string& path) {
  const double eps_mu = s.knowledge.thresholds.eps_mu;
  struct Sample {
    double t, d;
    int object;
  };
  std::vector<Sample> samples;
  for (const auto& b : run.beliefs) {
    const Plan* active = nullptr;
    for (const auto& p : run.plans)
      if (p.t <= b.t && p.object_id == b.object_id && p.found && !p.mu_offline.empty()) active = &p;
    // Condition (ii) is checked while a GraspObject localizes its object: outside such an action
    // (carrying, after release) mu_offline means nothing.
    bool grasping = false;
    for (const auto& a : run.actions)
      grasping = grasping || (a.activity == Activity::Grasp && a.object_id == b.object_id && a.start <= b.t && (a.end < 0 || b.t <= a.end));
    if (active == nullptr || b.held || !grasping) continue;
    const double d = (b.mean - active->mu_offline.front()).norm();
    if (std::isfinite(d)) samples.push_back({b.t, d, b.object_id});
  }
  double hi = eps_mu * 1.5;
  for (const auto& x : samples) hi = std::max(hi, x.d * 1.1);
  PlotFrame p{800, 400};
  p.t0 = 0.0;
  p.t1 = std::max(run.t_end, 1.0);
  p.y0 = 0.0;
  p.y1 = hi;
  p.log_y = false;
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 800, 400);
  checkSurface(surf, path);
  cairo_t* cr = cairo_create(surf);
  drawAxes(cr, p, "|mu_online - mu_offline| of the object being localized", "deviation [m]");
  colour(cr, kRed);
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, p.left, p.py(eps_mu));
  cairo_line_to(cr, p.w - p.right, p.py(eps_mu));
  cairo_stroke(cr);
  text(cr, p.w - p.right - 100, p.py(eps_mu) - 4, "eps_mu = " + fmt(eps_mu), 10.0);
  drawReplanLines(cr, p, run);
  int series = 0;
  for (const auto& o : s.knowledge.objects) {
    const Rgb c = kSeries[series++ % 5];
    colour(cr, c);
    for (const auto& x : samples) {
      if (x.object != o.id) continue;
      cairo_new_sub_path(cr);
      cairo_arc(cr, p.px(x.t), p.py(x.d), 2.0, 0, 2 * kPi);
    }
    cairo_fill(cr);
    text(cr, p.left + 8 + 90 * (series - 1), p.h - p.bottom - 8, "object " + std::to_string(o.id), 11.0);
  }
  if (samples.empty()) {
    colour(cr, kBlack);
    centredText(cr, p.w / 2, p.h / 2, "no belief update while a plan was active", 13.0);
  }
  cairo_destroy(cr);
  writePng(surf, path);
  cairo_surface_destroy(surf);
}

std::string mapTitle(const scenario::ScenarioWithTruth& s, const RunRecord& run, double t) {
  std::string title = s.knowledge.name + "  t = " + fmt(t, 4) + " s";
  std::string action;
  for (const auto& a : run.actions)
    if (a.start <= t && (a.end < 0 || a.end >= t)) action = a.label;
  if (!action.empty()) title += "  " + action;
  if (t >= run.t_end && !run.final_phase.empty()) title += "  " + run.final_phase;
  if (run.truncated) title += "  (recording truncated)";
  return title;
}

}  // namespace

MapFrame mapFrame(const Polygon& boundary, int width) {
  if (boundary.size() < 3) throw VizError("the workspace boundary has fewer than 3 vertices");
  if (width < 100) throw VizError("map width " + std::to_string(width) + " px is too small (at least 100)");
  const auto [lo, hi] = geometry::boundingBox(boundary);
  MapFrame f;
  f.margin = 20.0;
  f.top = kTitleBand;
  f.width = width;
  f.x0 = lo.x();
  f.y0 = lo.y();
  const double w = std::max(hi.x() - lo.x(), 1e-6);
  const double h = std::max(hi.y() - lo.y(), 1e-6);
  f.scale = (width - 2.0 * f.margin) / w;
  f.height = static_cast<int>(std::lround(h * f.scale + 2.0 * f.margin + f.top));
  return f;
}

std::map<std::string, double> firstSensed(const scenario::Truth& truth, const RunRecord& run, double tolerance) {
  std::map<std::string, double> out;
  auto note = [&](const std::string& name, double t) {
    auto it = out.find(name);
    if (it == out.end() || t < it->second) out[name] = t;
  };
  for (const auto& h : run.scan_hits) {
    for (const auto& o : truth.unknown_obstacles) {
      const double d = o.is_disk ? std::abs((h.point - o.disk.center).norm() - o.disk.radius)
                                 : std::abs(geometry::signedDistance(o.polygon, h.point));
      if (d <= tolerance) note(o.name, h.t);
    }
    for (const auto& p : truth.recognizable) {
      if (std::abs(geometry::signedDistance(p.vertices, h.point)) <= tolerance) note(p.name, h.t);
    }
  }
  for (const auto& r : run.recognitions) note(r.name, r.t);
  return out;
}

std::string snapshotName(double t) {
  std::ostringstream s;
  s << "map_t" << t << ".png";
  return s.str();
}

PanelLayout panelLayout(const MapFrame& f, std::size_t panels, int per_row, int panel_width) {
  if (panels == 0) throw VizError("a panel figure needs at least one snapshot time");
  if (panels > static_cast<std::size_t>(kMaxPanels)) {
    throw VizError(std::to_string(panels) + " panels are too many for one figure (at most " +
                   std::to_string(kMaxPanels) + ")");
  }
  if (per_row < 1 || per_row > kMaxPanels) {
    throw VizError("panels per row must be 1.." + std::to_string(kMaxPanels) + ", not " + std::to_string(per_row));
  }
  if (panel_width < 100) {
    throw VizError("panel width " + std::to_string(panel_width) + " px is too small (at least 100)");
  }
  if (f.width <= 0 || f.height <= 0) throw VizError("the map frame is empty");
  PanelLayout l;
  l.columns = static_cast<int>(std::min<std::size_t>(panels, static_cast<std::size_t>(per_row)));
  l.rows = static_cast<int>((panels + l.columns - 1) / l.columns);
  l.scale = static_cast<double>(panel_width) / f.width;
  l.panel_width = panel_width;
  l.panel_height = static_cast<int>(std::lround(f.height * l.scale));
  l.width = l.gap + l.columns * (l.panel_width + l.gap);
  l.height = l.gap + l.rows * (l.label_band + l.panel_height + l.gap);
  return l;
}

std::string panelLabel(std::size_t i, double t) {
  return "(" + std::string(1, static_cast<char>('a' + i % 26)) + ")  t = " + fmt(t, 4) + " s";
}

namespace {

enum class Format { Png, Svg };

/// One picture of w x h pixels into `path`, drawn by `draw`.
void writeFigure(const std::string& path, Format format, int w, int h, const std::function<void(cairo_t*)>& draw) {
  cairo_surface_t* surf = format == Format::Png ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h)
                                                : cairo_svg_surface_create(path.c_str(), w, h);
  checkSurface(surf, path);
  cairo_t* cr = cairo_create(surf);
  draw(cr);
  cairo_destroy(cr);
  if (format == Format::Png) {
    try {
      writePng(surf, path);
    } catch (...) {
      cairo_surface_destroy(surf);
      throw;
    }
    cairo_surface_destroy(surf);
    return;
  }
  cairo_surface_finish(surf);
  const auto status = cairo_surface_status(surf);
  cairo_surface_destroy(surf);
  if (status != CAIRO_STATUS_SUCCESS) throw VizError(path + ": cannot write the SVG: " + cairo_status_to_string(status));
}

/// The panel figure: each panel is the map as drawMap draws it, moved and scaled into its cell
/// (so a panel is exactly the map_t<t>.png picture, smaller), under its label.
void drawPanels(cairo_t* cr, const PanelLayout& l, const MapFrame& f, const scenario::ScenarioWithTruth& s,
                const RunRecord& run, const std::map<std::string, double>& sensed, const std::vector<double>& times) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  for (std::size_t i = 0; i < times.size(); ++i) {
    colour(cr, kBlack);
    text(cr, l.x(i) + 2, l.labelY(i) + 18, panelLabel(i, times[i]), 15.0, true);
    cairo_save(cr);
    cairo_translate(cr, l.x(i), l.y(i));
    cairo_scale(cr, l.scale, l.scale);
    // drawMap paints its background over the whole clip: keep it to this panel.
    cairo_rectangle(cr, 0, 0, f.width, f.height);
    cairo_clip(cr);
    drawMap(cr, f, s, run, sensed, times[i], mapTitle(s, run, times[i]));
    cairo_restore(cr);
    colour(cr, kGrey);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, l.x(i) - 0.5, l.y(i) - 0.5, l.panel_width + 1.0, l.panel_height + 1.0);
    cairo_stroke(cr);
  }
}

}  // namespace

std::vector<std::string> renderRun(const scenario::ScenarioWithTruth& s, const RunRecord& run,
                                   const std::string& out_dir, const RenderOptions& options) {
  if (!std::filesystem::is_directory(out_dir)) throw VizError(out_dir + ": not a directory");
  const MapFrame f = mapFrame(s.knowledge.workspace.boundary, options.width);
  // Checked before anything is written, so a bad request leaves no half set of pictures.
  for (double t : options.snapshot_times) {
    if (!std::isfinite(t) || t < 0) throw VizError("snapshot time " + fmt(t) + " is not a non-negative number");
    // A time past the end would show the final state under a wrong label.
    if (t > run.t_end + 1e-6) {
      throw VizError("snapshot time " + fmt(t, 6) + " s lies outside the run (t = 0.." + fmt(run.t_end, 6) + " s)");
    }
  }
  PanelLayout layout;
  if (options.panels) layout = panelLayout(f, options.snapshot_times.size(), options.panels_per_row, options.panel_width);
  const auto sensed = firstSensed(s.truth, run);
  std::vector<std::string> written;
  const auto dir = std::filesystem::path(out_dir);

  auto map = [&](double t, const std::string& name, Format format) {
    const std::string path = (dir / name).string();
    writeFigure(path, format, f.width, f.height,
                [&](cairo_t* cr) { drawMap(cr, f, s, run, sensed, t, mapTitle(s, run, t)); });
    written.push_back(path);
  };
  map(run.t_end, "map.png", Format::Png);
  map(run.t_end, "map.svg", Format::Svg);
  const std::string det = (dir / "det_sigma.png").string();
  plotDetSigma(s, run, det);
  written.push_back(det);
  const std::string mu = (dir / "mu_deviation.png").string();
  plotMuDeviation(s, run, mu);
  written.push_back(mu);
  if (options.panels) {
    for (const auto& [name, format] : {std::pair{"map_panels.png", Format::Png}, std::pair{"map_panels.svg", Format::Svg}}) {
      const std::string path = (dir / name).string();
      writeFigure(path, format, layout.width, layout.height,
                  [&](cairo_t* cr) { drawPanels(cr, layout, f, s, run, sensed, options.snapshot_times); });
      written.push_back(path);
    }
  } else {
    for (double t : options.snapshot_times) map(t, snapshotName(t), Format::Png);
  }
  return written;
}

}  // namespace rimp::viz
