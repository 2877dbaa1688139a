#include <cstdio>
#include <string>

#include "rt/sim/simulate.h"

namespace brake_hil::rt {

std::string CsvHeader(int num_cars) {
  std::string h = "t_s,handle,er_kpag,bp_head_kpag,flow_kg_s";
  for (int i = 1; i <= num_cars; ++i) {
    const std::string n = std::to_string(i);
    h += ",bp_car" + n + "_kpag,ar_car" + n + "_kpag,er_car" + n + "_kpag,bc_car" + n + "_kpag";
  }
  return h;
}

}  // namespace brake_hil::rt
