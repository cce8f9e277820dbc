#include "twin_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "relsafe/sim/input_error.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string circle_objects(double two_R) {
  return fmt::format("set object 1 circle at 0,0 size {:g} fs empty border lc rgb 'white' lw 2 front\n", two_R);
}

}  // namespace

verify::TwinMotion parse_twin_motion(const std::string& spec) {
  verify::TwinMotion m;
  if (spec.empty()) return m;
  constexpr double kMaxTwist = 1e3;  // m/s and rad/s, the parameter schema's speed limit
  const std::vector<double> v = parse_number_list(
      spec, "--twin-motion", "'vx,vy,omega' or 'vx,vy,omega,vx2,vy2,omega2' (robot 1's body twist, then robot 2's)",
      {3, 6}, -kMaxTwist, kMaxTwist);
  m.u_self = Twist2{Vec2(v[0], v[1]), v[2]};
  if (v.size() == 6) m.u_other = Twist2{Vec2(v[3], v[4]), v[5]};
  return m;
}

TwinSection write_twin_section(const fs::path& dir, const ParameterSet& ps, const verify::MapGrid& grid,
                               double range_variance, int threads, bool plots, const TwinSectionOptions& opt) {
  TwinSection out;
  const TagLayout layout = ps.layout_for(0);
  const double two_R = 2.0 * ps.R;
  const verify::TwinDistanceMap dist = verify::compute_twin_distance_map(layout, grid, threads);
  const verify::MapGrid sgrid = verify::thinned_grid(grid, opt.max_points);
  const verify::SeparationTimeMap sep =
      verify::compute_separation_time_map(layout, range_variance, sgrid, opt.motion, threads);
  const verify::TwinWorstOverHeading worst = verify::twin_worst_over_heading(dist, &sep);
  const verify::TwinMapStatistics st = verify::twin_map_statistics(dist, &sep, two_R, ps.rho_max);

  {
    std::string csv = "x,y,psi_deg,twin_distance,twin_heading_distance\n";
    for (int s = 0; s < grid.psi_deg.n; ++s)
      for (int j = 0; j < grid.y.n; ++j)
        for (int i = 0; i < grid.x.n; ++i) {
          const std::size_t k = grid.index(i, j, s);
          csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", grid.x.at(i), grid.y.at(j), grid.psi_deg.at(s),
                             dist.position_distance[k], dist.heading_distance[k]);
        }
    write_file_atomic(dir / "twin_grid.csv", csv);
  }
  {
    std::string csv = "x,y,psi_deg,separation_time,llr_at_horizon\n";
    for (int s = 0; s < sgrid.psi_deg.n; ++s)
      for (int j = 0; j < sgrid.y.n; ++j)
        for (int i = 0; i < sgrid.x.n; ++i) {
          const std::size_t k = sgrid.index(i, j, s);
          csv += fmt::format("{:.9g},{:.9g},{:.9g},{},{:.9g}\n", sgrid.x.at(i), sgrid.y.at(j), sgrid.psi_deg.at(s),
                             std::isfinite(sep.time[k]) ? fmt::format("{:.9g}", sep.time[k]) : std::string("inf"),
                             sep.llr_at_horizon[k]);
        }
    write_file_atomic(dir / "twin_separation.csv", csv);
  }
  // Worst over heading, for the figures: distance on the full grid, separation time on the thinned one
  // (infinite times shown at the horizon).
  {
    std::string a = "x,y,min_twin_distance\n", b = "x,y,max_separation_time\n";
    for (int j = 0; j < grid.y.n; ++j)
      for (int i = 0; i < grid.x.n; ++i)
        a += fmt::format("{:.9g},{:.9g},{:.9g}\n", grid.x.at(i), grid.y.at(j),
                         worst.min_position_distance[static_cast<std::size_t>(j * grid.x.n + i)]);
    for (int j = 0; j < sgrid.y.n; ++j)
      for (int i = 0; i < sgrid.x.n; ++i) {
        const double t = worst.max_separation_time[static_cast<std::size_t>(j * sgrid.x.n + i)];
        b += fmt::format("{:.9g},{:.9g},{:.9g}\n", sgrid.x.at(i), sgrid.y.at(j),
                         std::isfinite(t) ? t : opt.motion.horizon);
      }
    write_file_atomic(dir / "twin_worst_distance.csv", a);
    write_file_atomic(dir / "twin_worst_separation.csv", b);
  }

  if (plots && dist.twin.exists()) {
    std::ostringstream g;
    g << "set size ratio -1\nset xlabel 'x of p_{12}^1 [m]'\nset ylabel 'y of p_{12}^1 [m]'\nset palette rgb 33,13,10\n";
    g << fmt::format(
        "set title {} noenhanced\n",
        gp_quote(fmt::format("{}: distance |p - p'| to the mirror twin (min over psi); circle 2R", ps.name)));
    g << "set cblabel '|p - p''| [m]'\n" << circle_objects(two_R);
    g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", grid.x.lo, grid.x.hi, grid.y.lo, grid.y.hi);
    g << "plot 'twin_worst_distance.csv' skip 1 using 1:2:3 with image notitle\n";
    if (render_gnuplot(dir, "twin_distance", g.str(), 760, 640)) out.figures.push_back("twin_distance.png");

    std::ostringstream h;
    h << "set size ratio -1\nset xlabel 'x of p_{12}^1 [m]'\nset ylabel 'y of p_{12}^1 [m]'\nset palette rgb 21,22,23\n";
    // Two title lines joined in gnuplot ('a'."\n".'b'): gp_quote makes single-quoted literals, where "\n"
    // is no newline, so the newline is a double-quoted literal of its own that holds no user text.
    h << fmt::format(
        "set title {}.\"\\n\".{} noenhanced\n",
        gp_quote(fmt::format("{}: twin separation time (expected log-likelihood ratio reaches ln 99), max over psi",
                             ps.name)),
        gp_quote(fmt::format("robot 1 twist ({:g}, {:g}, {:g}), robot 2 ({:g}, {:g}, {:g}); {:g} s = not within the "
                             "horizon",
                             opt.motion.u_self.v.x(), opt.motion.u_self.v.y(), opt.motion.u_self.omega,
                             opt.motion.u_other.v.x(), opt.motion.u_other.v.y(), opt.motion.u_other.omega,
                             opt.motion.horizon)));
    h << fmt::format("set cblabel 'separation time [s]'\nset cbrange [0:{:g}]\n", opt.motion.horizon)
      << circle_objects(two_R);
    h << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", sgrid.x.lo, sgrid.x.hi, sgrid.y.lo,
                     sgrid.y.hi);
    h << "plot 'twin_worst_separation.csv' skip 1 using 1:2:3 with image notitle\n";
    if (render_gnuplot(dir, "twin_separation", h.str(), 760, 640)) out.figures.push_back("twin_separation.png");
  }

  out.json = {
      {"exists", dist.twin.exists()},
      {"reason", dist.twin.describe()},
      {"definition",
       "twin: the other relative pose with the same noiseless ranges, T' = sigma_1 o T o tau_2 (reflections across "
       "the two robots' tag lines); separation: D_k = sum_j |d(x_j) - d(x'_j)|^2 / (2 sigma^2) with both poses moved by "
       "the same known twists, time of D >= threshold"},
      {"motion",
       {{"u_self", {opt.motion.u_self.v.x(), opt.motion.u_self.v.y(), opt.motion.u_self.omega}},
        {"u_other", {opt.motion.u_other.v.x(), opt.motion.u_other.v.y(), opt.motion.u_other.omega}},
        {"Ts", opt.motion.Ts},
        {"horizon", opt.motion.horizon},
        {"threshold", opt.motion.threshold}}},
      {"separation_grid", verify::format_grid_spec(sgrid)},
      {"statistics",
       {{"cells", st.cells},
        {"median_twin_distance", st.median_position_distance},
        {"max_twin_distance", st.max_position_distance},
        {"separation_cells", st.separation_cells},
        {"never_separated", st.never_separated},
        {"median_separation_time", finite_or_null(st.median_separation_time)},
        {"max_finite_separation_time", st.max_finite_separation_time}}},
      {"files", {"twin_grid.csv", "twin_separation.csv", "twin_worst_distance.csv", "twin_worst_separation.csv"}}};
  if (dist.twin.exists()) {
    out.summary = fmt::format(
        "mirror twin: every pose has one (same four ranges); median twin distance {:.2f} m, max {:.2f} m (region)\n"
        "  separation with robot 1 moving ({:g}, {:g}) m/s, {:g} rad/s: median {} s, {} of {} cells not within {:g} s\n",
        st.median_position_distance, st.max_position_distance, opt.motion.u_self.v.x(), opt.motion.u_self.v.y(),
        opt.motion.u_self.omega,
        std::isfinite(st.median_separation_time) ? fmt::format("{:.2f}", st.median_separation_time) : "inf",
        st.never_separated, st.separation_cells, opt.motion.horizon);
  } else {
    out.summary = "mirror twin: none (" + dist.twin.describe() + ")\n";
  }
  return out;
}

}  // namespace relsafe::cli
