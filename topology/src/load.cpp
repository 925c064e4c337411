// Loading a topology file: bounded pre-scan, then boost::read_graphviz with dynamic properties,
// then the formation rules (Formation::build).
#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphviz.hpp>
#include <boost/property_map/dynamic_property_map.hpp>

#include "dot_scan.h"
#include "ids.h"
#include "wingman/topology/formation.h"

namespace wingman::topology {
namespace {

struct VertexProps {
  std::string id;
  std::vector<std::pair<std::string, std::string>> attrs;
};
struct EdgeProps {
  std::vector<std::pair<std::string, std::string>> attrs;
};
struct GraphProps {
  std::vector<std::pair<std::string, std::string>> attrs;
};
using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::bidirectionalS, VertexProps,
                                    EdgeProps, GraphProps>;
using Vertex = boost::graph_traits<Graph>::vertex_descriptor;
using Edge = boost::graph_traits<Graph>::edge_descriptor;

/// Records every attribute Boost reports, whatever its name, on vertex, edge or graph.
template <class Key>
class AttributeRecorder : public boost::dynamic_property_map {
 public:
  AttributeRecorder(Graph& g, std::string name) : g_(g), name_(std::move(name)) {}
  boost::any get(const boost::any&) override { return std::string(); }
  std::string get_string(const boost::any&) override { return std::string(); }
  void put(const boost::any& key, const boost::any& value) override {
    const auto& v = boost::any_cast<const std::string&>(value);
    attrs(boost::any_cast<Key>(key)).emplace_back(name_, v);
  }
  const std::type_info& key() const override { return typeid(Key); }
  const std::type_info& value() const override { return typeid(std::string); }

 private:
  std::vector<std::pair<std::string, std::string>>& attrs(Vertex v) { return g_[v].attrs; }
  std::vector<std::pair<std::string, std::string>>& attrs(Edge e) { return g_[e].attrs; }
  std::vector<std::pair<std::string, std::string>>& attrs(Graph*) { return g_[boost::graph_bundle].attrs; }
  Graph& g_;
  std::string name_;
};

// Graphviz's drawing attributes (graphviz.org/doc/info/attrs.html): accepted and ignored.
bool is_graphviz_attribute(const std::string& a) {
  static const std::set<std::string> kAttrs = {
      "_background", "area", "arrowhead", "arrowsize", "arrowtail", "bb", "beautify", "bgcolor",
      "center", "charset", "class", "cluster", "clusterrank", "color", "colorscheme", "comment",
      "compound", "concentrate", "constraint", "Damping", "decorate", "defaultdist", "dim",
      "dimen", "dir", "diredgeconstraints", "distortion", "dpi", "edgehref", "edgetarget",
      "edgetooltip", "edgeURL", "epsilon", "esep", "fillcolor", "fixedsize", "fontcolor",
      "fontname", "fontnames", "fontpath", "fontsize", "forcelabels", "gradientangle", "group",
      "head_lp", "headclip", "headhref", "headlabel", "headport", "headtarget", "headtooltip",
      "headURL", "height", "href", "id", "image", "imagepath", "imagepos", "imagescale",
      "inputscale", "K", "label", "label_scheme", "labelangle", "labeldistance", "labelfloat",
      "labelfontcolor", "labelfontname", "labelfontsize", "labelhref", "labeljust", "labelloc",
      "labeltarget", "labeltooltip", "labelURL", "landscape", "layer", "layerlistsep", "layers",
      "layerselect", "layersep", "layout", "len", "levels", "levelsgap", "lhead", "lheight",
      "linelength", "lp", "ltail", "lwidth", "margin", "maxiter", "mclimit", "mindist", "minlen",
      "mode", "model", "newrank", "nodesep", "nojustify", "normalize", "notranslate", "nslimit",
      "nslimit1", "oneblock", "ordering", "orientation", "outputorder", "overlap",
      "overlap_scaling", "overlap_shrink", "pack", "packmode", "pad", "page", "pagedir",
      "pencolor", "penwidth", "peripheries", "pin", "pos", "quadtree", "quantum", "radius",
      "rank", "rankdir", "ranksep", "ratio", "rects", "regular", "remincross", "repulsiveforce",
      "resolution", "root", "rotate", "rotation", "samehead", "sametail", "samplepoints",
      "scale", "searchsize", "sep", "shape", "shapefile", "showboxes", "sides", "size", "skew",
      "smoothing", "sortv", "splines", "start", "style", "stylesheet", "tail_lp", "tailclip",
      "tailhref", "taillabel", "tailport", "tailtarget", "tailtooltip", "tailURL", "target",
      "TBbalance", "tooltip", "truecolor", "URL", "vertices", "viewport", "voro_margin",
      "weight", "width", "xdotversion", "xlabel", "xlp", "z"};
  return kAttrs.count(a) > 0;
}

std::string unknown_attribute(const std::string& where, const std::string& attr,
                              const std::string& ours) {
  return where + ": unknown attribute '" + display_id(attr) + "'; wingman reads " + ours +
         " and accepts Graphviz drawing attributes";
}

// boost::detail::graph::edge_t numbers edges with an unguarded static counter: parse one file
// at a time.
std::mutex boost_parser_mutex;

}  // namespace

Formation parse_topology(std::string_view text, const std::string& name) {
  detail::ScanResult scan = detail::scan_dot(text, name);
  if (!scan.problems.empty()) throw TopologyError(std::move(scan.problems));

  Graph g;
  boost::dynamic_properties dp(
      [&g](const std::string& attr, const boost::any& key,
           const boost::any&) -> boost::shared_ptr<boost::dynamic_property_map> {
        if (key.type() == typeid(Vertex))
          return boost::make_shared<AttributeRecorder<Vertex>>(g, attr);
        if (key.type() == typeid(Edge)) return boost::make_shared<AttributeRecorder<Edge>>(g, attr);
        return boost::make_shared<AttributeRecorder<Graph*>>(g, attr);
      });
  dp.property("node_id", boost::get(&VertexProps::id, g));
  // Work around Boost 1.74 rejecting anonymous subgraphs `{ a b }` (see dot_scan.h).
  std::string boost_text;
  boost_text.reserve(text.size() + 9 * scan.anonymous_braces.size());
  std::size_t from = 0;
  for (std::size_t at : scan.anonymous_braces) {
    boost_text.append(text.substr(from, at - from)).append("subgraph ");
    from = at;
  }
  boost_text.append(text.substr(from));
  try {
    std::lock_guard<std::mutex> lock(boost_parser_mutex);
    boost::read_graphviz(boost_text, g, dp, "node_id");
  } catch (const std::exception& e) {  // syntax the pre-scan let through
    throw TopologyError({Problem{name, 0, std::string("DOT syntax error: ") + e.what()}});
  }

  std::vector<Problem> problems;
  auto line_of = [&](const std::string& id) -> std::size_t {
    auto it = scan.node_line.find(id);
    return it == scan.node_line.end() ? 0 : it->second;
  };

  std::vector<std::string> ids;
  std::vector<std::size_t> lines;
  for (auto v : boost::make_iterator_range(boost::vertices(g))) {
    ids.push_back(g[v].id);
    lines.push_back(line_of(g[v].id));
    for (const auto& [attr, value] : g[v].attrs)
      if (!is_graphviz_attribute(attr))
        problems.push_back(Problem{name, lines.back(),
                                   unknown_attribute("UAV " + display_id(g[v].id), attr, "none")});
  }

  // Edges in file order (a bidirectional adjacency_list keeps one edge list in insertion
  // order, which is the file's); the k-th occurrence of a -> b takes the k-th recorded line.
  std::map<std::pair<std::string, std::string>, std::size_t> occurrence;
  std::vector<Formation::EdgeSpec> edges;
  for (auto e : boost::make_iterator_range(boost::edges(g))) {
    Formation::EdgeSpec spec;
    spec.from = g[boost::source(e, g)].id;
    spec.to = g[boost::target(e, g)].id;
    auto key = std::make_pair(spec.from, spec.to);
    const std::size_t k = occurrence[key]++;
    auto it = scan.edge_lines.find(key);
    spec.line = it != scan.edge_lines.end() && k < it->second.size() ? it->second[k]
                                                                     : line_of(spec.to);
    const std::string label = "edge " + display_id(spec.from) + " -> " + display_id(spec.to);
    for (const auto& [attr, value] : g[e].attrs) {
      if (attr == "role") {
        if (value == "nominal")
          spec.nominal = true;
        else if (value == "backup")
          spec.nominal = false;
        else
          problems.push_back(Problem{name, spec.line,
                                     label + ": role=\"" + display_id(value) +
                                         "\"; expected role=nominal or role=backup"});
      } else if (!is_graphviz_attribute(attr)) {
        problems.push_back(
            Problem{name, spec.line, unknown_attribute(label, attr, "'role' (nominal|backup)")});
      }
    }
    edges.push_back(std::move(spec));
  }

  std::optional<std::string> lead;
  for (const auto& [attr, value] : g[boost::graph_bundle].attrs) {
    if (attr == "lead")
      lead = value;
    else if (!is_graphviz_attribute(attr))
      problems.push_back(Problem{name, 0, unknown_attribute("graph", attr, "'lead' (a UAV id)")});
  }

  try {
    Formation f = Formation::build(name, std::move(ids), std::move(lines), std::move(edges), lead,
                                   scan.lead_line);
    if (problems.empty()) return f;
  } catch (const TopologyError& e) {
    problems.insert(problems.end(), e.problems().begin(), e.problems().end());
  }
  std::stable_sort(problems.begin(), problems.end(), [](const Problem& a, const Problem& b) {
    return (a.line == 0 ? SIZE_MAX : a.line) < (b.line == 0 ? SIZE_MAX : b.line);
  });
  throw TopologyError(std::move(problems));
}

Formation load_topology(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw TopologyError({Problem{path, 0, "is a directory; expected a DOT topology file"}});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TopologyError({Problem{path, 0, "cannot open file for reading"}});
  // Read in blocks, up to one byte past the limit: a buffer of the limit's size zero-filled up
  // front would cost every agent a page fault per 4 KiB of it at start-up
  // (docs/performance.md#idle-wake-ups).
  std::string text;
  char block[1 << 16];
  while (text.size() <= kMaxFileBytes) {
    in.read(block, static_cast<std::streamsize>(sizeof block));
    text.append(block, static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) throw TopologyError({Problem{path, 0, "read error"}});
  if (text.size() > kMaxFileBytes)
    throw TopologyError({Problem{path, 0,
                                 "file is larger than " + std::to_string(kMaxFileBytes) +
                                     " bytes, the limit for a topology file"}});
  return parse_topology(text, path);
}

}  // namespace wingman::topology
