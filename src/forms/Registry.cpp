#include "forms/Registry.hpp"

#include <stdexcept>

#include "forms/conservative1d/ConservativeForm1D.hpp"
#include "forms/pairwise/PairwiseForm.hpp"
#include "forms/particle/SemiDiscretisation.hpp"

namespace lpm {

const std::vector<std::string>& form_names() {
  static const std::vector<std::string> names{"particle", "conservative"};
  return names;
}

std::string form_limitation(const FormOptions& o, int dim) {
  if (o.form == "particle") {
    if (o.order < 1 || o.order > 4) return "the particle form's WLS order is 1, 2, 3 or 4";
    if (o.geometry_alpha != 0 && dim != 1) return "radial geometry is 1D only";
    return {};
  }
  if (o.form == "conservative") {
    if (o.geometry_alpha != 0) return "the conservative form is planar only";
    if (o.order < 1 || o.order > 3) return "the conservative form's reconstruction order is 1, 2 or 3";
    if (dim >= 2 && o.order == 3)
      return "the 2D/3D conservative form reconstructs at order 1 or 2 (order 3 is 1D only so far)";
    return {};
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
    m.geometry_alpha = o.geometry_alpha;
    return std::make_unique<SemiDiscretisation<D>>(box, boundary, std::move(materials), initial, m);
  }
  if (o.form == "conservative") {
    if constexpr (D == 1) {
      const ConservativeForm1DOptions c{o.order, o.limited, o.limiter, o.vacuum_pressure};
      return std::make_unique<ConservativeForm1D>(box, boundary, std::move(materials), initial, c);
    } else {
      PairwiseOptions p;
      p.order = o.order == 1 ? ConservativeOrder::First
                : o.limited    ? ConservativeOrder::Limited
                               : ConservativeOrder::BeamWarming;
      p.limiter = o.limiter;
      p.support = o.support > 0.0 ? o.support : kPairwiseDefaultSupport;
      p.vacuum_pressure = o.vacuum_pressure;
      p.kernel_volumes = o.kernel_volumes;
      p.shear_dissipation = o.shear_dissipation;
      p.neighbor_skin = o.neighbor_skin;
      p.surface_closure = o.surface_closure;
      p.cfl_length = o.pair_cfl_spacing ? PairCfl::Spacing : PairCfl::Distance;
      return std::make_unique<PairwiseForm<D>>(box, boundary, std::move(materials), initial, p, o.positivity_cfl);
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
