#include "observability_report.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "output_dir.hpp"
#include "plot.hpp"
#include "relsafe/verify/degeneracy.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

/// A CSV field of free text: quoted, a quote written twice, a line break as a space (RFC 4180).
std::string csv_text(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string csv_num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  return fmt::format("{:.6g}", v);
}

/// gnuplot commands drawing the 2R disc, robot 1's tags and the axis labels of a map panel.
std::string map_decorations(const TagLayout& layout, double two_R) {
  std::string g;
  g += "set size ratio -1\nset xlabel 'x of p_{12}^1 [m]'\nset ylabel 'y of p_{12}^1 [m]'\n";
  g += "unset object\n";
  g += fmt::format("set object 1 circle at 0,0 size {:g} front fs empty border lc rgb 'white' lw 2 dt 2\n", two_R);
  for (Eigen::Index n = 0; n < layout.self.cols(); ++n)
    g += fmt::format(
        "set object {} circle at {:g},{:g} size 0.04 front fs solid 1.0 border lc rgb 'black' fc rgb 'white'\n", 10 + n,
        layout.self(0, n), layout.self(1, n));
  return g;
}

/// `plot` clauses marking flagged cells of a CSV whose flag bitmask is in column `fcol`.
std::string flag_markers(const std::string& file, const std::string& every, int fcol) {
  std::string g;
  g += fmt::format(
      ", {0} skip 1 {1} using 1:((int(${2}) & 2) && !(int(${2}) & 1) ? $2 : 1/0) with points pt 7 ps 0.25 "
      "lc rgb '#bbbbbb' title 'three tags collinear'",
      gp_quote(file), every, fcol);
  g += fmt::format(
      ", {0} skip 1 {1} using 1:((int(${2}) & 1) ? $2 : 1/0) with points pt 7 ps 0.45 lc rgb 'black' "
      "title 'all tags collinear (rank loss)'",
      gp_quote(file), every, fcol);
  g += fmt::format(
      ", {0} skip 1 {1} using 1:((int(${2}) & 4) ? $2 : 1/0) with points pt 2 ps 0.9 lw 2 lc rgb 'red' "
      "title 'coincident tags'",
      gp_quote(file), every, fcol);
  g += ", 1/0 with points pt 6 ps 1.2 lc rgb 'black' title \"robot 1's tags\"";
  g += ", 1/0 with lines dt 2 lw 2 lc rgb 'black' title '2R disc'";
  return g;
}

std::string colour_setup(const ColourRange& r, const std::string& label) {
  return fmt::format(
      "set logscale cb\nset cbrange [{:.6g}:{:.6g}]\nset format cb '10^{{%L}}'\nset cblabel {}\n"
      "set palette defined (0 '#000004', 1 '#3b0f70', 2 '#8c2981', 3 '#de4968', 4 '#fe9f6d', 5 '#fcfdbf')\n",
      r.lo, r.hi, gp_quote(label));
}

}  // namespace

nlohmann::json json_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json layout_json(const TagLayout& layout) {
  auto tags = [](const TagMatrix& T) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < T.cols(); ++i) a.push_back({T(0, i), T(1, i)});
    return a;
  };
  return {{"tags1", tags(layout.self)}, {"tags2", tags(layout.other)}};
}

nlohmann::json witness_json(const verify::GeometryWitness& w) {
  return {{"start", w.start},
          {"pose", {{"x", w.pose(0)}, {"y", w.pose(1)}, {"psi_deg", w.pose(2) * kRadToDeg}}},
          {"distance", w.pose.head<2>().norm()},
          {"layout", layout_json(w.layout)},
          {"eigenvalues", {w.spectrum.eig[0], w.spectrum.eig[1], w.spectrum.eig[2]}},
          {"lambda_min", w.spectrum.lambda_min()},
          {"condition", json_number(w.spectrum.condition())},
          {"crlb_position", json_number(w.spectrum.crlb_position)},
          {"rank", w.rank},
          {"exact_flags", verify::degeneracy_kinds(w.flags)},
          {"collinearity_width", w.collinearity_width},
          {"feasible", w.feasible}};
}

std::string observability_grid_csv(const verify::ObservabilityMap& m) {
  std::string out = "x,y,psi_deg,lambda1,lambda2,lambda3,condition,rank,crlb_position,flags,kinds\n";
  out.reserve(m.lambda1.size() * 72);
  const int nx = m.grid.x.n, ny = m.grid.y.n;
  for (int s = 0; s < m.grid.psi_deg.n; ++s)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t k = m.grid.index(i, j, s);
        fmt::format_to(std::back_inserter(out), "{:.6g},{:.6g},{:.6g},{},{},{},{},{},{},{},{}\n", m.grid.x.at(i),
                       m.grid.y.at(j), m.grid.psi_deg.at(s), csv_num(m.lambda1[k]), csv_num(m.lambda2[k]),
                       csv_num(m.lambda3[k]), csv_num(m.condition(k)), int(m.rank[k]), csv_num(m.crlb_position[k]),
                       int(m.flags[k]), verify::degeneracy_label(m.flags[k]));
      }
  return out;
}

std::string observability_worst_csv(const verify::ObservabilityMap& m, const verify::WorstOverHeading& w) {
  std::string out = "x,y,lambda1_min,condition_max,crlb_position_max,rank_min,flags_any,kinds,psi_deg_at_min\n";
  for (int j = 0; j < w.ny; ++j)
    for (int i = 0; i < w.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(w.nx) + static_cast<std::size_t>(i);
      fmt::format_to(std::back_inserter(out), "{:.6g},{:.6g},{},{},{},{},{},{},{:.6g}\n", m.grid.x.at(i),
                     m.grid.y.at(j), csv_num(w.lambda1[c]), csv_num(w.condition[c]), csv_num(w.crlb_position[c]),
                     int(w.rank[c]), int(w.flags[c]), verify::degeneracy_label(w.flags[c]),
                     m.grid.psi_deg.at(w.worst_slice[c]));
    }
  return out;
}

nlohmann::json observability_flags_json(const verify::ObservabilityMap& m) {
  nlohmann::json flagged = nlohmann::json::array();
  std::size_t counts[3] = {0, 0, 0};
  for (std::size_t k = 0; k < m.flags.size(); ++k) {
    if (m.flags[k] == 0) continue;
    const RelState x = m.pose(k);
    const int s = static_cast<int>(k / (static_cast<std::size_t>(m.grid.x.n) * static_cast<std::size_t>(m.grid.y.n)));
    const double psi_deg = m.grid.psi_deg.at(s);
    // The details from the same double coordinates the map used.
    const verify::DegeneracyReport rep = verify::classify_tag_points(
        verify::tag_points(x.head<2>(), verify::rotate_other_tags(m.layout, verify::rotation_degrees(psi_deg))));
    counts[0] += (m.flags[k] & verify::kAllCollinear) ? 1 : 0;
    counts[1] += (m.flags[k] & verify::kThreeCollinear) ? 1 : 0;
    counts[2] += (m.flags[k] & verify::kCoincident) ? 1 : 0;
    nlohmann::json e = {{"x", x(0)},
                        {"y", x(1)},
                        {"psi_deg", psi_deg},
                        {"kinds", verify::degeneracy_kinds(m.flags[k])},
                        {"rank", int(m.rank[k])},
                        {"lambda_min", m.lambda1[k]}};
    if (!rep.collinear_triples.empty()) e["collinear_triples"] = rep.collinear_triples;
    if (!rep.coincident_pairs.empty()) e["coincident_pairs"] = rep.coincident_pairs;
    flagged.push_back(std::move(e));
  }
  const verify::LayoutDegeneracy ld = verify::layout_degeneracy(m.layout);
  return {
      {"predicate",
       "CGAL::orientation with CGAL::Exact_predicates_inexact_constructions_kernel: exact for the double coordinates "
       "of the tags in robot 1's frame (own tags r_n; the other robot's tags p + R(psi) r_m, with R(psi) exact at "
       "multiples of 90 degrees); no floating-point threshold"},
      {"tag_numbers", "own tags n = 1..N1, the other robot's m = N1+1..N1+N2 (thesis: 1, 2 and 3, 4)"},
      {"kinds",
       {{"all_collinear", "every tag on one line: the snapshot information loses rank (two tags per robot)"},
        {"three_collinear", "three distinct tags of both robots on one line, not all: no rank loss by itself"},
        {"coincident", "an own tag and an other-robot tag at the same point: zero range, Jacobian row undefined"}}},
      {"layout", layout_json(m.layout)},
      {"layout_properties", ld.notes},
      {"rank_tolerance", m.rank_tolerance},
      {"counts", {{"all_collinear", counts[0]}, {"three_collinear", counts[1]}, {"coincident", counts[2]}}},
      {"flagged", flagged}};
}

ColourRange lambda_colour_range(const std::vector<const verify::ObservabilityMap*>& maps) {
  double hi = 0.0, lo_pos = std::numeric_limits<double>::infinity();
  for (const auto* m : maps)
    for (double l : m->lambda1) {
      if (std::isfinite(l)) hi = std::max(hi, l);
      if (l > 0.0) lo_pos = std::min(lo_pos, l);
    }
  ColourRange r;
  if (!(hi > 0.0)) return r;
  r.hi = hi;
  r.lo = std::max(std::isfinite(lo_pos) ? lo_pos : hi * 1e-9, hi * 1e-9);
  if (!(r.lo < r.hi)) r.lo = r.hi * 1e-3;
  return r;
}

std::string slice_figure_name(double psi_deg) {
  const std::string v = fmt::format("{:.6g}", std::abs(psi_deg));
  const auto dot = v.find('.');
  const std::string whole = v.substr(0, dot);
  const std::string frac = dot == std::string::npos ? std::string() : v.substr(dot + 1);
  return fmt::format("map_psi{}{:0>3}{}{}", psi_deg < 0 ? "m" : "", whole, frac.empty() ? "" : "p", frac);
}

std::vector<std::string> write_observability_figures(const fs::path& dir, const std::string& title,
                                                     const verify::ObservabilityMap& m, double two_R,
                                                     const ColourRange& range) {
  std::vector<std::string> made;
  const std::size_t per_slice = static_cast<std::size_t>(m.grid.x.n) * static_cast<std::size_t>(m.grid.y.n);
  const double floor = range.lo;
  const std::string lam_label = "{/Symbol l}_{min}(H^T V^{-1} H)   [1/m^2, 1/rad^2]";
  if (m.grid.x.n >= 2 && m.grid.y.n >= 2) {
    for (int s = 0; s < m.grid.psi_deg.n; ++s) {
      const double psi = m.grid.psi_deg.at(s);
      const std::string name = slice_figure_name(psi);
      const std::string every = fmt::format("every ::{}::{}", static_cast<std::size_t>(s) * per_slice,
                                            static_cast<std::size_t>(s + 1) * per_slice - 1);
      std::ostringstream g;
      g << map_decorations(m.layout, two_R) << colour_setup(range, lam_label);
      g << fmt::format("set title {} noenhanced\n", gp_quote(fmt::format("{}: smallest eigenvalue of the information, "
                                                                         "ψ₁₂ = {:g} deg",
                                                                         title, psi)));
      g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", m.grid.x.lo, m.grid.x.hi, m.grid.y.lo,
                       m.grid.y.hi);
      g << "set key below horizontal\nfloor = " << fmt::format("{:.6g}", floor) << "\n";
      g << fmt::format("plot {0} skip 1 {1} using 1:2:($4 > floor ? $4 : floor) with image notitle",
                       gp_quote("grid.csv"), every)
        << flag_markers("grid.csv", every, 10) << "\n";
      if (render_gnuplot(dir, name, g.str(), 760, 720)) made.push_back(name + ".png");
    }
  }
  // Worst case over the sampled headings: λ_min and κ side by side.
  if (m.grid.x.n >= 2 && m.grid.y.n >= 2) {
    std::ostringstream g;
    g << fmt::format("set multiplot layout 1,2 title {} noenhanced\n",
                     gp_quote(fmt::format("{}: worst case over the {} sampled headings ({:g} to {:g} deg)", title,
                                          m.grid.psi_deg.n, m.grid.psi_deg.lo, m.grid.psi_deg.hi)));
    g << map_decorations(m.layout, two_R) << colour_setup(range, "min over {/Symbol y} of " + lam_label);
    g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", m.grid.x.lo, m.grid.x.hi, m.grid.y.lo,
                     m.grid.y.hi);
    g << "set key below horizontal\nfloor = " << fmt::format("{:.6g}", floor) << "\n";
    g << "set title 'smallest eigenvalue (information in the worst direction)'\n";
    g << "plot 'worst.csv' skip 1 using 1:2:($3 > floor ? $3 : floor) with image notitle"
      << flag_markers("worst.csv", "", 7) << "\n";
    // Condition number panel.
    double kmax = 1.0;
    for (std::size_t k = 0; k < m.lambda1.size(); ++k)
      if (std::isfinite(m.condition(k))) kmax = std::max(kmax, m.condition(k));
    kmax = std::min(kmax * 10.0, 1e16);
    g << fmt::format(
        "set cbrange [1:{:.6g}]\nset cblabel 'max over {{/Symbol y}} of condition number {{/Symbol k}} "
        "(singular: top of the scale)'\nkcap = {:.6g}\n",
        kmax, kmax);
    g << "set palette defined (0 '#fcfdbf', 1 '#fe9f6d', 2 '#de4968', 3 '#8c2981', 4 '#3b0f70', 5 '#000004')\n";
    g << "set title 'condition number {/Symbol l}_{max} / {/Symbol l}_{min}'\n";
    g << "plot 'worst.csv' skip 1 using 1:2:(strcol(4) eq 'inf' || $4 > kcap ? kcap : $4) with image notitle"
      << flag_markers("worst.csv", "", 7) << "\n";
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "map_worst", g.str(), 1480, 720)) made.push_back("map_worst.png");
  }
  return made;
}

std::vector<std::string> write_layout_comparison(const fs::path& dir, const std::string& title,
                                                 const std::vector<verify::LayoutScore>& scores,
                                                 const std::vector<verify::ObservabilityMap>& maps, double two_R) {
  std::vector<std::string> made;
  fs::create_directories(dir);
  std::string csv =
      "layout,tags1,tags2,cells,rank_deficient,all_collinear,three_collinear,coincident,min_lambda1,median_lambda1,"
      "median_crlb_position,p95_crlb_position,max_condition,adversarial_lambda_min,adversarial_x,adversarial_y,"
      "adversarial_psi_deg,adversarial_exact_flags\n";
  auto tags = [](const TagMatrix& T) {
    std::string s;
    for (Eigen::Index i = 0; i < T.cols(); ++i) s += fmt::format("{}({:g} {:g})", i ? " " : "", T(0, i), T(1, i));
    return s;
  };
  for (const auto& sc : scores) {
    const auto& st = sc.stats;
    const auto& w = sc.adversarial;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{}\n", csv_text(sc.layout.name),
                       tags(sc.layout.layout.self), tags(sc.layout.layout.other), st.cells, st.rank_deficient,
                       st.all_collinear, st.three_collinear, st.coincident, csv_num(st.min_lambda1),
                       csv_num(st.median_lambda1), csv_num(st.median_crlb_position), csv_num(st.p95_crlb_position),
                       csv_num(st.max_condition), csv_num(w.objective), w.pose(0), w.pose(1), w.pose(2) * kRadToDeg,
                       verify::degeneracy_label(w.flags));
  }
  write_file_atomic(dir / "layouts.csv", csv);
  std::vector<const verify::ObservabilityMap*> ptrs;
  for (const auto& m : maps) ptrs.push_back(&m);
  const ColourRange range = lambda_colour_range(ptrs);
  for (std::size_t k = 0; k < maps.size(); ++k)
    write_file_atomic(dir / fmt::format("worst_{}.csv", k),
                      observability_worst_csv(maps[k], verify::worst_over_heading(maps[k])));
  if (maps.empty() || maps.front().grid.x.n < 2 || maps.front().grid.y.n < 2) return made;
  const int n = static_cast<int>(maps.size());
  const int cols = std::min(n, 3), rows = (n + cols - 1) / cols;
  std::ostringstream g;
  g << fmt::format("set multiplot layout {},{} title {} noenhanced\n", rows, cols,
                   gp_quote(fmt::format("{}: worst case over heading of λ_min, same colour scale", title)));
  g << colour_setup(range, "{/Symbol l}_{min} [1/m^2, 1/rad^2]");
  g << "floor = " << fmt::format("{:.6g}", range.lo) << "\nunset key\n";
  const auto& m0 = maps.front();
  g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", m0.grid.x.lo, m0.grid.x.hi, m0.grid.y.lo,
                   m0.grid.y.hi);
  for (std::size_t k = 0; k < maps.size(); ++k) {
    const auto& sc = scores[k];
    g << map_decorations(maps[k].layout, two_R);
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote(fmt::format("{}: worst {:.2g}, median {:.2g}, rank < 3 at {}", sc.layout.name,
                                          sc.stats.min_lambda1, sc.stats.median_lambda1, sc.stats.rank_deficient)));
    const std::string f = fmt::format("worst_{}.csv", k);
    g << fmt::format(
        "plot {0} skip 1 using 1:2:($3 > floor ? $3 : floor) with image, "
        "{0} skip 1 using 1:((int($7) & 1) ? $2 : 1/0) with points pt 7 ps 0.3 lc rgb 'black'\n",
        gp_quote(f));
  }
  g << "unset multiplot\n";
  if (render_gnuplot(dir, "layouts", g.str(), 470 * cols + 60, 450 * rows + 50)) made.push_back("layouts.png");
  return made;
}

std::string layout_comparison_table(const std::vector<verify::LayoutScore>& scores) {
  std::string t = fmt::format("{:<22} {:>6} {:>9} {:>11} {:>12} {:>12} {:>14}\n", "layout", "cells", "rank<3",
                              "min lam1", "median lam1", "median CRLB", "adversarial");
  for (const auto& sc : scores) {
    t += fmt::format("{:<22} {:>6} {:>9} {:>11.3g} {:>12.3g} {:>10.3g} m {:>14.3g}\n", sc.layout.name.substr(0, 22),
                     sc.stats.cells, sc.stats.rank_deficient, sc.stats.min_lambda1, sc.stats.median_lambda1,
                     sc.stats.median_crlb_position, sc.adversarial.objective);
  }
  return t;
}

// ---- simulate: the Gramian -----------------------------------------------------------------------

double gramian_threshold(const Scenario& sc, int robot, const GramianReportOptions& opt) {
  return opt.poor_threshold >= 0.0 ? opt.poor_threshold
                                   : verify::default_poor_threshold(sc.params.gamma[static_cast<std::size_t>(robot)]);
}

nlohmann::json write_run_gramian(const fs::path& dir, const std::string& dir_name, const Scenario& sc, int k,
                                 std::span<const StepRecord> steps, const GramianReportOptions& opt,
                                 RunFigureFacts* run0) {
  verify::GramianOptions go;
  go.window = opt.window;
  go.Ts = sc.estimator.Ts;
  go.t0 = steps.empty() ? 0.0 : steps.front().t;
  {
    const auto g = verify::simulated_run_gramians(sc, steps, go);
    std::string csv =
        "t,k,x1,y1,x2,y2,gram_lmin1,gram_cond1,gram_rank1,snap_lmin1,snap_rank1,poor1,"
        "gram_lmin2,gram_cond2,gram_rank2,snap_lmin2,snap_rank2,poor2\n";
    const std::array<double, 2> thr{gramian_threshold(sc, 0, opt), gramian_threshold(sc, 1, opt)};
    for (std::size_t j = 0; j < g[0].size(); ++j) {
      const int step = g[0][j].k;
      const StepRecord& r = steps[static_cast<std::size_t>(step)];
      csv += fmt::format("{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g}", r.t, step, r.pose[0].p.x(), r.pose[0].p.y(),
                         r.pose[1].p.x(), r.pose[1].p.y());
      for (int i = 0; i < 2; ++i) {
        const verify::GramianSample& s = g[static_cast<std::size_t>(i)][j];
        csv += fmt::format(",{},{},{},{},{},{}", csv_num(s.gramian.lambda_min()), csv_num(s.gramian.condition()),
                           s.gramian_rank, csv_num(s.snapshot.lambda_min()), s.snapshot_rank,
                           int(s.gramian.lambda_min() < thr[static_cast<std::size_t>(i)]));
      }
      csv += '\n';
    }
    write_file_atomic(dir / dir_name / "runs" / fmt::format("run_{:03d}_gramian.csv", k), csv);
    if (run0) {  // the colour range of the figure
      double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
      for (const auto& gi : g)
        for (const auto& smp : gi) {
          if (smp.gramian.lambda_min() > 0.0) lo = std::min(lo, smp.gramian.lambda_min());
          hi = std::max(hi, smp.gramian.lambda_min());
        }
      run0->gramian_lo = lo;
      run0->gramian_hi = hi;
    }
    nlohmann::json robots = nlohmann::json::array();
    for (int i = 0; i < 2; ++i) {
      const auto& samples = g[static_cast<std::size_t>(i)];
      const verify::GramianRunSummary st =
          verify::summarize_gramian_run(samples, thr[static_cast<std::size_t>(i)], sc.filter.activation_range, go);
      nlohmann::json pw = nlohmann::json::array();
      for (const auto& w : st.poor)
        pw.push_back({{"from", w.t_from},
                      {"to", w.t_to},
                      {"windows", w.samples},
                      {"min_lambda_min", w.min_lambda},
                      {"at", w.t_min},
                      {"min_distance", w.min_distance},
                      {"near", w.min_distance < sc.filter.activation_range}});
      robots.push_back({{"robot", i + 1},
                        {"poor_threshold", st.threshold},
                        {"windows", st.windows},
                        {"poor_windows", st.poor_windows},
                        {"poor_windows_near", st.poor_windows_near},
                        {"activation_range", sc.filter.activation_range},
                        {"min_lambda_min", json_number(st.min_lambda_min)},
                        {"snapshot_rank_deficient_steps", st.snapshot_rank_deficient_steps},
                        {"restored_by_motion_steps", st.restored_by_motion_steps},
                        {"poor", pw}});
    }
    return {{"window_steps", opt.window},
            {"window_seconds", opt.window * sc.estimator.Ts},
            {"file", fmt::format("{}/runs/run_{:03d}_gramian.csv", dir_name, k)},
            {"robots", robots}};
  }
}

std::vector<std::string> write_gramian_figures(const fs::path& dir, const std::vector<VariantResult>& variants,
                                               const GramianReportOptions& opt) {
  std::vector<std::string> made;
  if (opt.window < 1 || variants.empty()) return made;
  const Scenario& sc0 = variants.front().scenario;
  const int nv = static_cast<int>(variants.size());
  if (!variants.front().run0.present) return made;  // no time series (--series 0)
  Eigen::AlignedBox2d bounds;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& v : variants) {
    bounds.extend(v.run0.bounds);
    lo = std::min(lo, v.run0.gramian_lo);
    hi = std::max(hi, v.run0.gramian_hi);
  }
  if (!(hi > 0.0)) hi = 1.0;
  if (!std::isfinite(lo) || !(lo < hi)) lo = hi * 1e-3;
  lo = std::max(lo, hi * 1e-9);
  const double half = 0.5 * bounds.sizes().maxCoeff() + sc0.params.R + 0.3;
  const Vec2 c = bounds.center();
  std::ostringstream g;
  g << "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset key below horizontal\n";
  g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", c.x() - half, c.x() + half, c.y() - half,
                   c.y() + half);
  g << fmt::format("set logscale cb\nset cbrange [{:.6g}:{:.6g}]\nset format cb '%.3g'\n", lo, hi);
  {  // 1-2-5 ticks: the range often spans a decade or two only
    std::string tics;
    for (double dec = std::pow(10.0, std::floor(std::log10(lo))); dec <= hi; dec *= 10.0)
      for (double m : {1.0, 2.0, 5.0})
        if (m * dec >= lo && m * dec <= hi) tics += fmt::format("{}{:g}", tics.empty() ? "" : ", ", m * dec);
    if (!tics.empty()) g << "set cbtics (" << tics << ")\n";
  }
  g << "set cblabel '{/Symbol l}_{min} of the window Gramian W (own estimator)'\n";
  g << "set palette defined (0 '#000004', 1 '#3b0f70', 2 '#8c2981', 3 '#de4968', 4 '#fe9f6d', 5 '#fcfdbf')\n";
  g << fmt::format("floor = {:.6g}\n", lo);
  g << fmt::format("set multiplot layout 1,{} title {} noenhanced\n", nv,
                   gp_quote(fmt::format("{}: run 0 coloured by the observability Gramian over {} steps ({:g} s); "
                                        "grey halo: poor windows",
                                        sc0.name, opt.window, opt.window * sc0.estimator.Ts)));
  for (const auto& v : variants) {
    const std::string f = gp_quote(v.dir_name + "/runs/run_000_gramian.csv");
    g << fmt::format("set title {} noenhanced\n", gp_quote(v.dir_name));
    g << fmt::format(
        "plot {0} skip 1 using ($12 > 0 ? $3 : 1/0):4 with points pt 7 ps 1.6 lc rgb '#c8c8c8' title 'poor window', "
        "{0} skip 1 using ($18 > 0 ? $5 : 1/0):6 with points pt 7 ps 1.6 lc rgb '#c8c8c8' notitle, "
        "{0} skip 1 using 3:4:($7 > floor ? $7 : floor) with points pt 7 ps 0.5 lc palette title 'robot 1', "
        "{0} skip 1 using 5:6:($13 > floor ? $13 : floor) with points pt 5 ps 0.5 lc palette title 'robot 2'\n",
        f);
  }
  g << "unset multiplot\n";
  if (render_gnuplot(dir, "gramian_trajectories", g.str(), 560 * nv + 120, 700))
    made.push_back("gramian_trajectories.png");
  return made;
}

}  // namespace relsafe::cli
