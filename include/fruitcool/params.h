/**
# params — the case file

A case file is an INI file (parsed with inih) whose sections and keys are
declared once, in `params.def`. Every key has a type, a default, a unit, a
range and a line of help. Loading a file checks each value as it is read and
reports the file and line of the first problem; an unknown section or key is
an error. `--set section.key=value` on the command line overrides a value
after the file is read.
*/
#ifndef FRUITCOOL_PARAMS_H
#define FRUITCOOL_PARAMS_H

#include "fruitcool/core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_PARAM_STRLEN 256
#define FC_PARAM_LISTLEN 8192

typedef enum fc_param_type {
	FC_PT_real,
	FC_PT_int,
	FC_PT_bool,
	FC_PT_str,
	FC_PT_list
} fc_param_type;

#define FC_PCTYPE_real double
#define FC_PCTYPE_int long
#define FC_PCTYPE_bool int
#define FC_PCTYPE_str char
#define FC_PCTYPE_list char
#define FC_PDIM_real
#define FC_PDIM_int
#define FC_PDIM_bool
#define FC_PDIM_str [FC_PARAM_STRLEN]
#define FC_PDIM_list [FC_PARAM_LISTLEN]

/* One struct per section: fc_params_shape, fc_params_dem, ... */
#define FC_SECTION(s, help) typedef struct fc_params_##s {
#define P(s, k, t, def, unit, lo, hi, help) FC_PCTYPE_##t k FC_PDIM_##t;
#define FC_END(s) } fc_params_##s;
#include "fruitcool/params.def"
#undef FC_SECTION
#undef P
#undef FC_END

/** All parameters of a case. Plain data: copy it freely. */
typedef struct fc_params {
#define FC_SECTION(s, help) fc_params_##s s;
#define P(s, k, t, def, unit, lo, hi, help)
#define FC_END(s)
#include "fruitcool/params.def"
#undef FC_SECTION
#undef P
#undef FC_END
	/* where each value came from: 0 default, 1 file, 2 --set */
	unsigned char origin[512];
	/* the case-file line of each value (a list: of its first entry) */
	int line[512];
	char source[4096]; /* path of the case file ("" when none) */
} fc_params;

/** Description of one parameter, for listings and generic access. */
typedef struct fc_param_info {
	const char *section;
	const char *key;
	fc_param_type type;
	const char *def;  /* default, as written in a case file */
	const char *unit;
	double lo, hi;    /* inclusive range of real and int values */
	const char *help;
	size_t offset;    /* of the value inside fc_params */
} fc_param_info;

/** Number of parameters and the i-th description (NULL past the end). */
FC_API int fc_params_count(void);
FC_API const fc_param_info *fc_params_info(int i);
/** Look a parameter up; NULL when unknown. */
FC_API const fc_param_info *fc_params_find(const char *section,
                                           const char *key);
/** Help line of a section, NULL when unknown. */
FC_API const char *fc_params_section_help(const char *section);

/** Fill every parameter with its default. */
FC_API void fc_params_default(fc_params *p);

/**
 * Read a case file over the current values. Errors (FC_ERR_PARSE, FC_ERR_ARG,
 * FC_ERR_IO) name the file and line: unknown section or key, value out of
 * range or of the wrong type, malformed line.
 */
FC_API fc_status fc_params_load(fc_params *p, const char *path);
/** The same from a string; `name` is used in messages. */
FC_API fc_status fc_params_load_string(fc_params *p, const char *text,
                                       const char *name);

/** Apply one `section.key=value` override (from --set). */
FC_API fc_status fc_params_set(fc_params *p, const char *assignment);
/** Set one value from text, checked; `where` prefixes error messages. */
FC_API fc_status fc_params_set_value(fc_params *p, const char *section,
                                     const char *key, const char *value,
                                     const char *where, int origin);

/** Format the current value of a parameter as case-file text. */
FC_API void fc_params_format(const fc_params *p, const fc_param_info *in,
                             char *out, size_t n);

/**
 * Write every parameter as a complete case file (the effective
 * configuration, with units and help as comments). `sections` is a
 * comma-separated list to restrict the output, or NULL for all.
 */
FC_API fc_status fc_params_write(const fc_params *p, FILE *f,
                                 const char *sections);

/** Write the parameter listing of `fruitcool help params` (Markdown table
 * when `markdown` is non-zero). */
FC_API void fc_params_help(FILE *f, int markdown);

/** Where a value came from, for messages: "FILE:LINE: section.key",
 * "--set section.key" or "section.key" (a default). */
FC_API void fc_params_where(const fc_params *p, const char *section,
                            const char *key, char *buf, size_t n);

/** Hash of the values of the listed sections (comma-separated). */
FC_API uint64_t fc_params_hash(const fc_params *p, const char *sections);
/** The same without the keys of `skip` (comma-separated section.key, NULL:
 * none): as if they did not exist, so that a key added later leaves the
 * hashes of stored results as they were. */
FC_API uint64_t fc_params_hash_skip(const fc_params *p, const char *sections,
                                    const char *skip);

#ifdef __cplusplus
}
#endif
#endif
