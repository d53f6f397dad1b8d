#include "quadnav/planning/astar.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>

namespace quadnav {

std::string_view toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInvalidGoal:
      return "invalid_goal";
    case PlanStatus::kTimeout:
      return "timeout";
  }
  return "unknown";
}

namespace {

struct Move {
  int di, dj, dk;
  float cost;
};

std::vector<Move> makeMoves() {
  std::vector<Move> m;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int n = std::abs(di) + std::abs(dj) + std::abs(dk);
        if (n == 0) continue;
        m.push_back({di, dj, dk, static_cast<float>(std::sqrt(static_cast<double>(n)))});
      }
  return m;
}

float octile(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  int d[3] = {std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])};
  std::sort(d, d + 3);  // d[0] ≤ d[1] ≤ d[2]
  constexpr float s2 = 1.41421356f, s3 = 1.73205081f;
  // Slightly below the exact value so float rounding cannot make it inadmissible.
  return 0.99999f * (s3 * d[0] + s2 * (d[1] - d[0]) + (d[2] - d[1]));
}

}  // namespace

GridPath AStarPlanner::solve(int start, int goal, double deadline_s) const {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  GridPath out;
  const int n = grid_.size();
  if (start < 0 || start >= n || grid_.occupied(start)) {
    out.status = PlanStatus::kInvalidStart;
    return out;
  }
  if (goal < 0 || goal >= n || grid_.occupied(goal)) {
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  static const std::vector<Move> moves = makeMoves();
  const Eigen::Vector3i dims = grid_.dims();
  const Eigen::Vector3i gc = grid_.cell(goal);
  constexpr float inf = std::numeric_limits<float>::infinity();
  std::vector<float> g(n, inf);
  std::vector<int> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  g[start] = 0.0f;
  open.push({octile(grid_.cell(start), gc), start});
  auto freeCell = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2] &&
           !grid_.occupied(grid_.index(i, j, k));
  };
  while (!open.empty()) {
    const int cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    ++out.expanded;
    if (cur == goal) break;
    if (deadline_s > 0.0 && (out.expanded & 1023) == 0 &&
        std::chrono::duration<double>(Clock::now() - t0).count() > deadline_s) {
      out.status = PlanStatus::kTimeout;
      return out;
    }
    const Eigen::Vector3i c = grid_.cell(cur);
    for (const Move& m : moves) {
      const int i = c[0] + m.di, j = c[1] + m.dj, k = c[2] + m.dk;
      if (!freeCell(i, j, k)) continue;
      // No corner cutting: every face neighbour the move passes must be free.
      if ((m.di && (m.dj || m.dk) && !freeCell(i, c[1], c[2])) ||
          (m.dj && (m.di || m.dk) && !freeCell(c[0], j, c[2])) ||
          (m.dk && (m.di || m.dj) && !freeCell(c[0], c[1], k)))
        continue;
      const int nb = grid_.index(i, j, k);
      if (closed[nb]) continue;
      const float ng = g[cur] + m.cost;
      if (ng < g[nb]) {
        g[nb] = ng;
        parent[nb] = cur;
        open.push({ng + octile(Eigen::Vector3i(i, j, k), gc), nb});
      }
    }
  }
  if (!closed[goal]) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  for (int c = goal; c != -1; c = parent[c]) out.cells.push_back(c);
  std::reverse(out.cells.begin(), out.cells.end());
  out.cost = 0.0;
  for (std::size_t i = 1; i < out.cells.size(); ++i)
    out.cost += (grid_.center(out.cells[i]) - grid_.center(out.cells[i - 1])).norm();
  out.status = PlanStatus::kSolved;
  return out;
}

}  // namespace quadnav
