#include "aarvis/config/drogue_model_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "toml_reader.hpp"

namespace aarvis::config {
namespace {

constexpr const char* kTable = "drogue_model";
constexpr double kMinDiameter = 0.1;  // m: a drogue; smaller is a unit error
constexpr double kMaxDiameter = 5.0;

// A non-empty array of at most kMaxModelFileEdges elements (count: its size).
const toml::array* edge_array(detail::Reader& r, const toml::table& t, const char* key,
                              const char* path, int* count) noexcept {
  if (!r.ok()) return nullptr;
  const toml::node* n = t.get(std::string_view(key));
  if (n == nullptr) {
    (void)r.fail("%s:%d: [%s] is missing key '%s' (an array)", path, detail::line_of(t), kTable,
                 key);
    return nullptr;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    (void)r.fail("%s:%d: '%s.%s' must be an array, got %s", path, detail::line_of(*n), kTable, key,
                 detail::type_name(n->type()));
    return nullptr;
  }
  if (a->size() > static_cast<std::size_t>(kMaxModelFileEdges)) {
    (void)r.fail("%s:%d: '%s.%s' holds %zu edges, at most %d", path, detail::line_of(*n), kTable,
                 key, a->size(), kMaxModelFileEdges);
    return nullptr;
  }
  *count = static_cast<int>(a->size());
  return a;
}

}  // namespace

const char* to_string(EdgeStep s) noexcept {
  return s == EdgeStep::BrighterOutward ? "brighter-outward" : "darker-outward";
}

bool check_drogue_model(const char* name, const DrogueModelFile& m, io::ErrorText& error) noexcept {
  if (!(m.outer_diameter_m >= kMinDiameter && m.outer_diameter_m <= kMaxDiameter)) {
    error.set("%s: '%s.outer_diameter_m' = %g is out of range [%g, %g] m", name, kTable,
              m.outer_diameter_m, kMinDiameter, kMaxDiameter);
    return false;
  }
  if (!(m.centre_diameter_m > 0.0 && m.centre_diameter_m < m.outer_diameter_m)) {
    error.set("%s: '%s.centre_diameter_m' = %g must lie in (0, outer_diameter_m = %g) m", name,
              kTable, m.centre_diameter_m, m.outer_diameter_m);
    return false;
  }
  if (m.edge_count < 0 || m.edge_count > kMaxModelFileEdges) {
    error.set("%s: %d edges, at most %d", name, m.edge_count, kMaxModelFileEdges);
    return false;
  }
  const double outer_r = 0.5 * m.outer_diameter_m;
  for (int i = 0; i < m.edge_count; ++i) {
    const double r = m.edge_radius_m[i];
    if (!(r > 0.0 && r < outer_r)) {
      error.set("%s: '%s.edge_radius_m' element %d = %g m is not inside the outer radius %g m",
                name, kTable, i, r, outer_r);
      return false;
    }
    if (i > 0 && !(r < m.edge_radius_m[i - 1])) {
      error.set("%s: '%s.edge_radius_m' element %d = %g m: the radii must fall from the rim "
                "inward (element %d is %g m)",
                name, kTable, i, r, i - 1, m.edge_radius_m[i - 1]);
      return false;
    }
    if (m.edge_polarity[i] != EdgeStep::BrighterOutward &&
        m.edge_polarity[i] != EdgeStep::DarkerOutward) {
      error.set("%s: '%s.edge_polarity' element %d is not a polarity", name, kTable, i);
      return false;
    }
  }
  return true;
}

bool load_drogue_model(const char* path, ConfigText& text, DrogueModelFile& out,
                       io::ErrorText& error) noexcept {
  std::size_t n = 0;
  if (!detail::read_checked_text(path, "drogue model file", text, n, error)) return false;
  toml::parse_result result = toml::parse(std::string_view(text.bytes, n), std::string_view(path));
  if (!result) {
    const toml::parse_error& e = result.error();
    error.set("%s:%d: TOML syntax error: %.*s", path, static_cast<int>(e.source().begin.line),
              static_cast<int>(e.description().size()), e.description().data());
    return false;
  }
  detail::Reader r(path, error);
  static const char* const kRoot[] = {kTable};
  r.only(result.table(), nullptr, kRoot, 1);
  const toml::table* t = r.table(result.table(), kTable);
  if (t == nullptr) return false;
  static const char* const kKeys[] = {"outer_diameter_m", "centre_diameter_m", "edge_radius_m",
                                      "edge_polarity", "source"};
  r.only(*t, kTable, kKeys, 5);
  DrogueModelFile m;
  (void)r.real(*t, kTable, "outer_diameter_m", kMinDiameter, kMaxDiameter, "m",
               m.outer_diameter_m);
  (void)r.real(*t, kTable, "centre_diameter_m", 0.0, kMaxDiameter, "m", m.centre_diameter_m);
  int nr = 0;
  int np = 0;
  const toml::array* radii = edge_array(r, *t, "edge_radius_m", path, &nr);
  const toml::array* pols = edge_array(r, *t, "edge_polarity", path, &np);
  (void)r.string(*t, kTable, "source", m.source, kModelSourceCapacity);
  if (!r.ok()) return false;
  int line = detail::line_of(*t);
  if (const toml::node* rn = t->get("edge_radius_m"); rn != nullptr) line = detail::line_of(*rn);
  if (nr != np) {
    error.set("%s:%d: '%s.edge_radius_m' has %d elements, 'edge_polarity' %d: one polarity per "
              "edge",
              path, line, kTable, nr, np);
    return false;
  }
  m.edge_count = nr;
  for (int i = 0; i < nr; ++i) {
    const toml::node* e = radii->get(static_cast<std::size_t>(i));
    const toml::node* p = pols->get(static_cast<std::size_t>(i));
    if (e == nullptr || p == nullptr) return false;  // i < size(): present
    if (e->is_floating_point()) {
      m.edge_radius_m[i] = e->as_floating_point()->get();
    } else if (e->is_integer()) {
      m.edge_radius_m[i] = static_cast<double>(e->as_integer()->get());
    } else {
      error.set("%s:%d: '%s.edge_radius_m' element %d must be a number, got %s", path, line, kTable,
                i, detail::type_name(e->type()));
      return false;
    }
    const std::string_view s = p->is_string() ? p->as_string()->get() : std::string_view();
    if (s == "brighter-outward") {
      m.edge_polarity[i] = EdgeStep::BrighterOutward;
    } else if (s == "darker-outward") {
      m.edge_polarity[i] = EdgeStep::DarkerOutward;
    } else {
      error.set("%s:%d: '%s.edge_polarity' element %d must be \"brighter-outward\" or "
                "\"darker-outward\"",
                path, detail::line_of(*p), kTable, i);
      return false;
    }
  }
  if (!check_drogue_model(path, m, error)) return false;
  out = m;
  return true;
}

bool write_drogue_model(const char* path, const DrogueModelFile& m, io::ErrorText& error) noexcept {
  if (!check_drogue_model(path, m, error)) return false;
  for (const char* c = m.source; *c != '\0'; ++c) {
    if (*c == '"' || *c == '\\' || *c < 0x20 || *c > 0x7E) {
      error.set("%s: the source text must be printable ASCII without quotes or backslashes", path);
      return false;
    }
  }
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) {
    error.set("%s: cannot write: %s", path, std::strerror(errno));
    return false;
  }
  int w = std::fprintf(f,
                       "# aarvis drogue model (docs/drogue-model.md): the drogue's concentric "
                       "edges.\n[drogue_model]\nouter_diameter_m = %.4f\ncentre_diameter_m = %.4f\n"
                       "edge_radius_m = [",
                       m.outer_diameter_m, m.centre_diameter_m);
  for (int i = 0; i < m.edge_count && w > 0; ++i) {
    w = std::fprintf(f, "%s%.4f", i > 0 ? ", " : "", m.edge_radius_m[i]);
  }
  if (w > 0) w = std::fprintf(f, "]\nedge_polarity = [");
  for (int i = 0; i < m.edge_count && w > 0; ++i) {
    w = std::fprintf(f, "%s\"%s\"", i > 0 ? ", " : "", to_string(m.edge_polarity[i]));
  }
  if (w > 0) w = std::fprintf(f, "]\nsource = \"%s\"\n", m.source[0] != '\0' ? m.source : "-");
  const bool ok = w > 0 && std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    error.set("%s: write failed: %s", path, std::strerror(errno));
    return false;
  }
  return true;
}

}  // namespace aarvis::config
