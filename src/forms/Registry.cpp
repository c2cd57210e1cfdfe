#include "forms/Registry.hpp"

#include <stdexcept>

#include "forms/conservative1d/ConservativeForm1D.hpp"
#include "forms/particle/SemiDiscretisation.hpp"

namespace lpm {

const std::vector<std::string>& form_names() {
  static const std::vector<std::string> names{"particle", "conservative"};
  return names;
}

std::string form_limitation(const FormOptions& o, int dim) {
  if (o.form == "particle") {
    if (o.order < 1 || o.order > 4) return "the particle form's WLS order is 1, 2, 3 or 4";
    return {};
  }
  if (o.form == "conservative") {
    if (o.order < 1 || o.order > 3) return "the conservative form's reconstruction order is 1, 2 or 3";
    if (dim == 1) return {};
    return "the conservative form has no right-hand side yet";
  }
  return "unknown form \"" + o.form + "\"";
}

template <int D>
std::unique_ptr<Form<D>> make_form(const FormOptions& o, const Box<D>& box, const BoundaryKinds<D>& boundary,
                                   std::vector<Eos> materials, const Particles<D>& initial) {
  if (const std::string why = form_limitation(o, D); !why.empty()) throw std::invalid_argument(why);
  if (o.form == "particle") {
    MolOptions m;
    m.spatial_order = o.order;
    m.limited = o.limited;
    m.search = o.search;
    m.weight = o.weight;
    m.support = o.support;
    m.skin = o.skin;
    m.vacuum_pressure = o.vacuum_pressure;
    return std::make_unique<SemiDiscretisation<D>>(box, boundary, std::move(materials), initial, m);
  }
  if constexpr (D == 1) {
    if (o.form == "conservative") {
      const ConservativeForm1DOptions c{o.order, o.limited, o.limiter, o.vacuum_pressure};
      return std::make_unique<ConservativeForm1D>(box, boundary, std::move(materials), initial, c);
    }
  }
  throw std::invalid_argument("unknown form \"" + o.form + "\"");
}

template std::unique_ptr<Form<1>> make_form<1>(const FormOptions&, const Box<1>&, const BoundaryKinds<1>&,
                                               std::vector<Eos>, const Particles<1>&);
template std::unique_ptr<Form<2>> make_form<2>(const FormOptions&, const Box<2>&, const BoundaryKinds<2>&,
                                               std::vector<Eos>, const Particles<2>&);
template std::unique_ptr<Form<3>> make_form<3>(const FormOptions&, const Box<3>&, const BoundaryKinds<3>&,
                                               std::vector<Eos>, const Particles<3>&);

}  // namespace lpm
