// range: who is close enough to hear whom, from each agent's COMMUNICATION_AREA circle(R)
// and its states x and y. The distance d between sender and receiver is compared with their
// radii; `area` says whose:
//
//   sender    (default) d <= R_sender: a transmitter's reach (the paper's "filter all the
//             messages outside a circle centred in the robot")
//   receiver  d <= R_receiver: a receiver's sensitivity
//   both      d <= min(R_sender, R_receiver): both must reach
//   either    d <= max(R_sender, R_receiver): one of them suffices
//
// The boundary is included (d == R is in range), so circle(0) reaches only agents at the very
// same point. An agent without COMMUNICATION_AREA has an infinite radius: its own radius never
// limits it (with `sender`, it reaches everyone; with `both`, only the other's radius counts).
// An agent that has no position — its behaviour has no states x and y, or they are not
// finite — cannot be placed, so this stage does not restrict its links at all, in either
// direction, whatever the mode: it hears and is heard by everyone the other stages allow.
//
// Parameters:
//   area  sender  whose circle decides: sender, receiver, both or either
//
// Example:
//   AGENTS:
//   - agent: r
//     COUNT: 100
//     COMMUNICATION_AREA: circle(10)
//     ...
//   COMMUNICATION:
//   - plugin: range
//     area: both
//
// Cost. updateFilter() keeps the placed agents in a uniform grid over their bounding box whose
// cell is the median radius, kept large enough that the grid has O(N) cells: each update
// writes the agents' positions in place and moves only those that changed cell, and lays the
// grid out again (a counting sort, O(N + cells)) only when that would be cheaper or the grid
// no longer fits the agents (no allocation once warm). Each sender's circle then scans only the
// cells it overlaps, the senders spread over the server's threads (updateRows). With N agents at
// constant density the update is O(N), not O(N^2): 10,000 agents with circle(10) in
// 1 km x 1 km (about 3 neighbours each) take about 1 ms per update on a 2-core VM, against
// about 230 ms for all pairs. `receiver`, `both` with unbounded agents, and `either` also
// look around every receiver (the inverse lists), about twice the work.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace {

using ascari::AgentId;

enum class Area { sender, receiver, both, either };

struct RangeParameters {
  Area area = Area::sender;
};

const char* area_name(Area a) {
  switch (a) {
    case Area::sender: return "sender";
    case Area::receiver: return "receiver";
    case Area::both: return "both";
    case Area::either: return "either";
  }
  return "?";
}

// d(a, b) <= r, exactly as the brute force would compute it (symmetric in a and b).
inline bool within(double ax, double ay, double bx, double by, double r) {
  const double dx = bx - ax, dy = by - ay;
  return dx * dx + dy * dy <= r * r;
}

// Finite x and y: the agent has a place in the grid.
inline bool placeable(const ascari::Position& p) { return std::isfinite(p.x) & std::isfinite(p.y); }

// What the grid reads of every agent, instead of its 72-byte view: the snapshot's packed
// positions, and the radii, which stay the same from step to step.
struct Places {
  std::span<const ascari::Position> points;  // by agent
  std::vector<double> radii;                 // by agent: COMMUNICATION_AREA's R, copied when the agents change
};

// A uniform grid over the placed agents, kept from one update to the next: the agents of a
// cell are contiguous in `entries_`, with their positions and radii, so that a scan reads
// memory in order instead of visiting every agent's view. Agents move a little between
// updates and rarely change cell, so an update writes every agent's position in place and
// moves only those whose cell changed; it lays the grid out again (a counting sort) only when
// the cell size wanted changes, when the number of agents does, when too many agents have left
// the cells it was laid out over, or when moving those that changed cell would cost more than
// laying out everyone. Any layout gives the same agents within a circle, only the speed differs.
class Grid {
public:
  struct Entry {
    double x, y, radius;
    AgentId id;
  };

  void reserve(std::size_t agents) {
    entries_.reserve(agents);
    cell_of_.reserve(agents);
    slot_of_.reserve(agents);
    moves_.reserve(agents);
    start_.reserve(8 * agents + 8);
  }

  // This update's places; at least one agent placeable. `cell` > 0 is the smallest cell size
  // wanted (the grid may take a larger one for its box).
  void update(const Places& places, double cell) {
    if (places.points.size() != cell_of_.size() || cell != wanted_cell_) return build(places, cell);
    moves_.clear();
    std::size_t outside = 0;
    // In locals: the stores to the entries could alias the members, which would then be read
    // again for every agent.
    const double columns = nx_, rows = ny_, x0 = x0_, y0 = y0_;
    const std::uint32_t parked = parking();
    const std::size_t n = places.points.size();
    for (AgentId a = 0; a < n; ++a) {
      const ascari::Position& v = places.points[a];
      // The radius came with the layout: it is the same at every step.
      Entry& e = entries_[slot_of_[a]];
      e.x = v.x;
      e.y = v.y;
      const double cx = coordinate(v.x, x0), cy = coordinate(v.y, y0);
      std::uint32_t c = parked;
      if (cx >= 0 && cx < columns && cy >= 0 && cy < rows) {  // the usual case; false for NaN and infinities
        c = static_cast<std::uint32_t>(cy) * static_cast<std::uint32_t>(columns) + static_cast<std::uint32_t>(cx);
      } else if (placeable(v)) {
        c = cell_at(v.x, v.y);
        ++outside;
      }
      if (c != cell_of_[a]) moves_.push_back({a, c});
    }
    // Agents outside the cells crowd the border cells: about one more per border cell at most.
    if (outside > nx_ + ny_) return build(places, cell);
    // Laying out costs a few times more per agent than a move per entry shifted or boundary
    // moved (the shifts are memmoves).
    std::size_t work = 0;
    for (const Move& m : moves_) {
      work += move_cost(m);
      if (work > 4 * n) return build(places, cell);
      move(m);
    }
  }

  // The placed agents, cell by cell (neighbours in space are mostly neighbours here).
  std::span<const Entry> entries() const { return std::span<const Entry>(entries_).first(start_[parking()]); }
  const Entry& entry(AgentId a) const { return entries_[slot_of_[a]]; }

  // Writes to `out` (room for every placed agent) the ids of the placed agents within r of
  // (x, y) (r finite, >= 0) and, with OwnRadius, whose own radius reaches (x, y) too; returns
  // how many. Branch-free in the scan: the hits are unpredictable, the writes are cheap.
  template <bool OwnRadius>
  std::size_t collect(double x, double y, double r, AgentId* out) const {
    // A margin far above rounding, so that no agent that `within` accepts is outside the cells.
    const double margin = 1e-9 * (std::abs(x) + std::abs(y) + r + 1.0);
    std::uint32_t cx0, cx1, cy0, cy1;
    if (!span(x - r - margin, x + r + margin, x0_, nx_, cx0, cx1) || !span(y - r - margin, y + r + margin, y0_, ny_, cy0, cy1)) return 0;
    std::size_t count = 0;
    for (std::uint32_t cy = cy0; cy <= cy1; ++cy) {
      const std::size_t row = static_cast<std::size_t>(cy) * nx_;
      for (std::size_t k = start_[row + cx0], end = start_[row + cx1 + 1]; k < end; ++k) {
        const Entry& e = entries_[k];
        bool hit = within(x, y, e.x, e.y, r);
        if constexpr (OwnRadius) hit = hit & within(x, y, e.x, e.y, e.radius);
        out[count] = e.id;
        count += hit;
      }
    }
    return count;
  }

private:
  struct Move {
    AgentId agent;
    std::uint32_t to;  // its new cell
  };

  // Lays the grid out over the placed agents' bounding box, with cells of at least `cell`.
  void build(const Places& places, double cell) {
    const std::span<const ascari::Position> agents = places.points;
    wanted_cell_ = cell;
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    std::size_t placed = 0;
    for (const ascari::Position& v : agents) {
      if (!placeable(v)) continue;
      ++placed;
      x0 = std::min(x0, v.x);
      x1 = std::max(x1, v.x);
      y0 = std::min(y0, v.y);
      y1 = std::max(y1, v.y);
    }
    const double w = x1 - x0, h = y1 - y0, n = static_cast<double>(placed);
    // At most about 2N cells in the box, and at most 2N + 1 along either side.
    cell = std::max({cell, std::sqrt(w * h / (2 * n)), std::max(w, h) / (2 * n)});
    if (!std::isfinite(cell) || !(cell > 0) || !std::isfinite(w) || !std::isfinite(h)) {
      // All agents at one point, or coordinates so large that the box overflows: one cell.
      cell = std::isfinite(cell) && cell > 0 ? cell : 1.0;
      nx_ = ny_ = 1;
    } else {
      nx_ = static_cast<std::uint32_t>(std::min(w / cell, 2 * n)) + 1;
      ny_ = static_cast<std::uint32_t>(std::min(h / cell, 2 * n)) + 1;
    }
    x0_ = x0;
    y0_ = y0;
    inverse_cell_ = 1.0 / cell;
    // Counting sort in ascending id order, the unplaced agents into the parking cell after the
    // last (never scanned); start_[c] is advanced while filling and shifted back afterwards.
    start_.assign(parking() + 2, 0);
    cell_of_.resize(agents.size());
    slot_of_.resize(agents.size());
    entries_.resize(agents.size());
    for (AgentId a = 0; a < agents.size(); ++a) {
      const ascari::Position& v = agents[a];
      cell_of_[a] = placeable(v) ? cell_at(v.x, v.y) : parking();
      ++start_[cell_of_[a] + 1];
    }
    for (std::size_t c = 0; c <= parking(); ++c) start_[c + 1] += start_[c];
    for (AgentId a = 0; a < agents.size(); ++a) {
      const ascari::Position& v = agents[a];
      slot_of_[a] = start_[cell_of_[a]]++;
      entries_[slot_of_[a]] = Entry{v.x, v.y, places.radii[a], a};
    }
    for (std::size_t c = parking() + 1; c > 0; --c) start_[c] = start_[c - 1];
    start_[0] = 0;
  }

  // Where the entry of m.agent goes: the first slot of its new cell when it moves towards the
  // end, the slot after the new cell's last when it moves towards the start.
  std::uint32_t destination(const Move& m) const { return m.to > cell_of_[m.agent] ? start_[m.to] - 1 : start_[m.to + 1]; }
  std::size_t move_cost(const Move& m) const {
    const std::uint32_t from = cell_of_[m.agent], p = slot_of_[m.agent], q = destination(m);
    return (p > q ? p - q : q - p) + (from > m.to ? from - m.to : m.to - from);
  }
  // Moves one entry to its new cell: the entries between shift by one slot towards where it
  // was, and the cells between move their boundary by one.
  void move(const Move& m) {
    const std::uint32_t from = cell_of_[m.agent], p = slot_of_[m.agent], q = destination(m);
    const auto slot = [this](std::uint32_t k) { return entries_.begin() + k; };
    if (m.to > from) {
      std::rotate(slot(p), slot(p + 1), slot(q + 1));
      for (std::uint32_t c = from + 1; c <= m.to; ++c) --start_[c];
    } else {
      std::rotate(slot(q), slot(p), slot(p + 1));
      for (std::uint32_t c = m.to + 1; c <= from; ++c) ++start_[c];
    }
    cell_of_[m.agent] = m.to;
    for (std::uint32_t k = std::min(p, q); k <= std::max(p, q); ++k) slot_of_[entries_[k].id] = k;
  }

  // The cell after the last, holding the agents without a place.
  std::uint32_t parking() const { return nx_ * ny_; }
  std::uint32_t cell_at(double x, double y) const {
    return index(coordinate(y, y0_), ny_) * nx_ + index(coordinate(x, x0_), nx_);
  }
  // Placing and looking up use the same monotonic map from a coordinate to a cell, so a point
  // in [lo, hi] is in a cell between those of lo and hi; agents that left the cells since they
  // were laid out are in the border cells.
  double coordinate(double v, double origin) const { return (v - origin) * inverse_cell_; }
  static std::uint32_t index(double c, std::uint32_t cells) { return c >= cells ? cells - 1 : c > 0 ? static_cast<std::uint32_t>(c) : 0; }
  // The cells [c0, c1] that [lo, hi] overlaps, the border cells included for what lies beyond
  // them; false when the bounds are NaN.
  bool span(double lo, double hi, double origin, std::uint32_t cells, std::uint32_t& c0, std::uint32_t& c1) const {
    const double a = std::floor(coordinate(lo, origin)), b = std::floor(coordinate(hi, origin));
    if (!(a <= b)) return false;
    c0 = index(a, cells);
    c1 = index(b, cells);
    return true;
  }

  double wanted_cell_ = 0;  // the `cell` the layout was made for
  double x0_ = 0, y0_ = 0, inverse_cell_ = 1;  // the corner of the cells and their inverse size
  std::uint32_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;    // per row-major cell and the parking cell, where its agents begin in entries_; one extra at the end
  std::vector<Entry> entries_;          // every agent, by cell
  std::vector<std::uint32_t> cell_of_;  // per agent
  std::vector<std::uint32_t> slot_of_;  // per agent: its index in entries_
  std::vector<Move> moves_;             // an update's agents that changed cell
};

// What one worker's rows need: a look-up's room for everyone, and the rows being made. On a
// cache line of its own: workers writing next to each other would slow each other down.
struct alignas(64) Scratch {
  std::vector<AgentId> near, list, tmp;
  void reserve(std::size_t n) {
    if (near.size() >= n) return;
    near.resize(n);
    list.reserve(n);
    tmp.reserve(n);
  }
};

class Range : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const RangeParameters d;
    return {"range",
            "1.0",
            "Lets an agent hear another only within COMMUNICATION_AREA circle(R) (distance from states x, y; "
            "boundary included). Agents without x/y are not restricted; no COMMUNICATION_AREA means R = infinity.",
            {{"area", area_name(d.area),
              "whose circle decides: sender (receiver within the sender's R), receiver (sender within the "
              "receiver's R), both (within both), either (within one of them)"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    if (const ascari::Value* v = setup.parameters.find("area")) {
      const std::string text = v->is_scalar() ? v->as_string() : std::string();
      if (text == "sender") {
        parameters_.area = Area::sender;
      } else if (text == "receiver") {
        parameters_.area = Area::receiver;
      } else if (text == "both") {
        parameters_.area = Area::both;
      } else if (text == "either") {
        parameters_.area = Area::either;
      } else {
        v->fail("area must be sender, receiver, both or either, got " + (v->is_scalar() ? "'" + text + "'" : std::string("a list or map")));
      }
    }
    reserve(setup.agents);
  }

  // Decides everything in updateFilter() and updateRows(): its receive() and forward() are the
  // defaults, no-ops.
  bool concurrent_senders() const override { return true; }

  // The grid and the inverse lists; the senders' rows are updateRows()'.
  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable& /*table*/) override {
    const std::span<const ascari::AgentView> agents = states.agents;
    const std::size_t n = agents.size();
    restricting_ = false;
    reserve(n);
    classify(states);
    if (placed_.empty()) return;  // nobody can be placed: nobody is restricted
    if (unbounded_.size() == placed_.size()) return;  // no finite circle: nobody is restricted
    grid_.update(places_, cell_);
    const Area area = parameters_.area;
    const bool inverted = area == Area::receiver || area == Area::either || (area == Area::both && !unbounded_.empty());
    if (inverted) invert(n);
    scratch_.resize(std::max<std::size_t>(scratch_.size(), states.workers));
    for (Scratch& w : scratch_) w.reserve(n);
    restricting_ = true;
  }

  // A sender's row reads the grid and the inverse lists, which updateFilter() made, and writes
  // the worker's scratch.
  bool rows_per_sender() const override { return true; }
  void updateRows(const ascari::AgentStates& states, std::span<const AgentId> senders, unsigned worker,
                  ascari::FilterTable& table) override {
    if (!restricting_) return;
    const std::size_t n = states.agents.size();
    Scratch& w = scratch_[worker];
    for (AgentId s : senders) {
      if (s >= n || !placeable(places_.points[s])) continue;  // not in the grid: not restricted
      const Grid::Entry& e = grid_.entry(s);
      const bool bounded = std::isfinite(e.radius);
      switch (parameters_.area) {
        case Area::sender:
          if (!bounded) continue;  // reaches everyone
          merge_into(w.list, near(e, false, w), unplaced_);
          break;
        case Area::receiver:
          merge_into(w.list, heard_by(s), global_);
          break;
        case Area::both:
          if (bounded) {
            merge_into(w.list, near(e, true, w), unplaced_);
          } else {
            merge_into(w.list, heard_by(s), global_);
          }
          break;
        case Area::either:
          if (!bounded) continue;  // reaches everyone
          merge_into(w.tmp, near(e, false, w), heard_by(s));
          merge_into(w.list, w.tmp, global_);
          break;
      }
      if (w.list.size() == n) continue;  // everyone after all
      table.restrict_to(s, w.list);
    }
  }

private:
  void reserve(std::size_t n) {
    if (n <= reserved_) return;
    reserved_ = n;
    places_.radii.reserve(n);
    was_placed_.reserve(n);
    placed_.reserve(n);
    unplaced_.reserve(n);
    unbounded_.reserve(n);
    global_.reserve(n);
    radii_.reserve(n);
    near_.resize(n);
    heard_start_.reserve(n + 1);
    heard_.reserve(4 * n);
    pairs_.reserve(4 * n);
    grid_.reserve(n);
  }

  // placed_: finite x and y; unplaced_: the rest; unbounded_: placed with infinite radius;
  // global_: unplaced_ and unbounded_ merged (those every placed sender reaches in receiver terms);
  // cell_, the grid's cell size, from the placed agents' radii. A radius is the config's, the same at every step: read from the views only when the
  // agents change. Usually no agent gained or lost its place since the last update: a pass
  // without branches tells, and the lists then stand.
  void classify(const ascari::AgentStates& states) {
    const std::span<const ascari::AgentView> agents = states.agents;
    const std::size_t n = agents.size();
    places_.points = states.positions;
    if (places_.radii.size() != n) {
      places_.radii.resize(n);
      for (AgentId a = 0; a < n; ++a) places_.radii[a] = agents[a].radius;
      was_placed_.assign(n, 2);  // neither placed nor not: every agent is classified below
    }
    bool changed = false;
    for (std::size_t a = 0; a < n; ++a) changed |= placeable(places_.points[a]) != was_placed_[a];
    if (!changed) return;
    placed_.clear();
    unplaced_.clear();
    unbounded_.clear();
    for (AgentId a = 0; a < n; ++a) {
      was_placed_[a] = placeable(places_.points[a]);
      if (was_placed_[a]) {
        placed_.push_back(a);
        if (!std::isfinite(places_.radii[a])) unbounded_.push_back(a);
      } else {
        unplaced_.push_back(a);
      }
    }
    merge_into(global_, unplaced_, unbounded_);
    cell_ = median_radius();
  }

  // The median finite radius of the placed agents (the grid adjusts it to its box). Radii
  // come from the config, so it changes only when the placed agents do; any cell size gives
  // the same result, only slower.
  double median_radius() {
    radii_.clear();
    for (AgentId a : placed_)
      if (std::isfinite(places_.radii[a])) radii_.push_back(places_.radii[a]);
    if (radii_.empty()) return 1.0;
    const auto mid = radii_.begin() + static_cast<std::ptrdiff_t>(radii_.size() / 2);
    std::nth_element(radii_.begin(), mid, radii_.end());
    return *mid > 0 ? *mid : 1.0;
  }

  // The placed agents within v's radius (and within their own when `both_radii`), sorted.
  std::span<const AgentId> near(const Grid::Entry& v, bool both_radii, Scratch& w) const {
    AgentId* out = w.near.data();
    const std::size_t count =
        both_radii ? grid_.collect<true>(v.x, v.y, v.radius, out) : grid_.collect<false>(v.x, v.y, v.radius, out);
    sort_short(out, count);
    return {out, count};
  }
  // Sorts a look-up's few ids. Up to 8 (the usual case) they go through a local array, padded
  // with the largest id and sorted by a branch-free network (5 compare-exchanges for up to 4,
  // 19 for up to 8): the branches of an insertion sort are unpredictable and cost more than the
  // scan itself.
  static void sort_short(AgentId* ids, std::size_t n) {
    if (n <= 1) return;
    if (n > 8) {
      std::sort(ids, ids + n);
      return;
    }
    AgentId a[8];
    const std::size_t width = n <= 4 ? 4 : 8;
    for (std::size_t k = 0; k < width; ++k) a[k] = k < n ? ids[k] : std::numeric_limits<AgentId>::max();
    const auto exchange = [&a](int i, int j) {
      const AgentId x = a[i], y = a[j];
      a[i] = x < y ? x : y;
      a[j] = x < y ? y : x;
    };
    if (width == 4) {
      exchange(0, 1), exchange(2, 3);
      exchange(0, 2), exchange(1, 3);
      exchange(1, 2);
      std::copy(a, a + n, ids);
      return;
    }
    exchange(0, 2), exchange(1, 3), exchange(4, 6), exchange(5, 7);
    exchange(0, 4), exchange(1, 5), exchange(2, 6), exchange(3, 7);
    exchange(0, 1), exchange(2, 3), exchange(4, 5), exchange(6, 7);
    exchange(2, 4), exchange(3, 5);
    exchange(1, 4), exchange(3, 6);
    exchange(1, 2), exchange(3, 4), exchange(5, 6);
    std::copy(a, a + n, ids);
  }

  // For every placed sender s, the placed receivers with a finite radius that contains s,
  // sorted: heard_by(s). Built by looking around each such receiver r (in grid order), a
  // counting sort of the (s, r) pairs by s, and a sort of each (short) list.
  void invert(std::size_t n) {
    pairs_.clear();
    for (const Grid::Entry& r : grid_.entries()) {
      if (!std::isfinite(r.radius)) continue;
      const std::size_t count = grid_.collect<false>(r.x, r.y, r.radius, near_.data());
      for (std::size_t k = 0; k < count; ++k) pairs_.push_back({near_[k], r.id});
    }
    heard_start_.assign(n + 1, 0);
    for (const Pair& p : pairs_) ++heard_start_[p.sender + 1];
    for (std::size_t a = 0; a < n; ++a) heard_start_[a + 1] += heard_start_[a];
    heard_.resize(pairs_.size());
    for (const Pair& p : pairs_) heard_[heard_start_[p.sender]++] = p.receiver;
    for (std::size_t a = n; a > 0; --a) heard_start_[a] = heard_start_[a - 1];
    heard_start_[0] = 0;
    for (std::size_t a = 0; a < n; ++a) sort_short(heard_.data() + heard_start_[a], heard_start_[a + 1] - heard_start_[a]);
  }
  std::span<const AgentId> heard_by(AgentId s) const {
    return std::span<const AgentId>(heard_).subspan(heard_start_[s], heard_start_[s + 1] - heard_start_[s]);
  }

  // out = a ∪ b, both sorted and without repeats.
  static void merge_into(std::vector<AgentId>& out, std::span<const AgentId> a, std::span<const AgentId> b) {
    out.resize(a.size() + b.size());
    out.erase(std::set_union(a.begin(), a.end(), b.begin(), b.end(), out.begin()), out.end());
  }

  struct Pair {
    AgentId sender, receiver;
  };

  RangeParameters parameters_;
  Places places_;  // this update's
  std::vector<std::uint8_t> was_placed_;  // per agent, at the last classify()
  Grid grid_;
  std::size_t reserved_ = 0;
  std::vector<AgentId> placed_, unplaced_, unbounded_, global_;
  std::vector<double> radii_;
  double cell_ = 1.0;  // the placed agents' median radius, at the last classification
  std::vector<AgentId> near_;  // invert()'s look-ups, room for everyone
  std::vector<Scratch> scratch_;  // per worker of updateRows()
  bool restricting_ = false;      // this step's updateFilter() left rows to restrict
  std::vector<std::uint32_t> heard_start_;
  std::vector<AgentId> heard_;
  std::vector<Pair> pairs_;
};

}  // namespace

ASCARI_PLUGIN(Range)
