/* Private declarations of the validate module: the case functions. */
#ifndef FC_VALIDATE_IMPL_H
#define FC_VALIDATE_IMPL_H

#include "fruitcool/fruitcool.h"

#define FC_CASE(name, speed, fn, desc) \
	fc_status fn(fc_vv_report *r, const fc_vv_opts *o);
#include "validate/cases.def"
#undef FC_CASE

#endif
