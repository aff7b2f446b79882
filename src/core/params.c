/* The case-file parameter table generated from params.def, read with inih. */
#include "fruitcool/params.h"

#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const fc_param_info table[] = {
#define FC_SECTION(s, help)
#define P(s, k, t, def, unit, lo, hi, help) \
	{#s, #k, FC_PT_##t, def, unit, lo, hi, help, offsetof(fc_params, s.k)},
#define FC_END(s)
#include "fruitcool/params.def"
#undef FC_SECTION
#undef P
#undef FC_END
};

static const struct {
	const char *name, *help;
} sections[] = {
#define FC_SECTION(s, help) {#s, help},
#define P(s, k, t, def, unit, lo, hi, help)
#define FC_END(s)
#include "fruitcool/params.def"
#undef FC_SECTION
#undef P
#undef FC_END
};

#define NTABLE ((int)(sizeof table / sizeof table[0]))
#define NSECTIONS ((int)(sizeof sections / sizeof sections[0]))

_Static_assert(sizeof table / sizeof table[0] <=
                       sizeof(((fc_params *)0)->origin),
               "enlarge fc_params.origin");

int fc_params_count(void) { return NTABLE; }

const fc_param_info *fc_params_info(int i)
{
	return i >= 0 && i < NTABLE ? &table[i] : NULL;
}

const fc_param_info *fc_params_find(const char *section, const char *key)
{
	for (int i = 0; i < NTABLE; i++)
		if (!strcmp(table[i].section, section) &&
		    !strcmp(table[i].key, key))
			return &table[i];
	return NULL;
}

const char *fc_params_section_help(const char *section)
{
	for (int i = 0; i < NSECTIONS; i++)
		if (!strcmp(sections[i].name, section))
			return sections[i].help;
	return NULL;
}

static int index_of(const fc_param_info *in) { return (int)(in - table); }

static int parse_bool(const char *v, int *out)
{
	static const char *const yes[] = {"1", "yes", "true", "on"};
	static const char *const no[] = {"0", "no", "false", "off"};
	for (int i = 0; i < 4; i++) {
		if (!strcasecmp(v, yes[i])) {
			*out = 1;
			return 0;
		}
		if (!strcasecmp(v, no[i])) {
			*out = 0;
			return 0;
		}
	}
	return -1;
}

/* Store a checked value; `append` adds a line to a list. */
static fc_status store(fc_params *p, const fc_param_info *in, const char *v,
                       const char *where, int append)
{
	char *base = (char *)p + in->offset;
	switch (in->type) {
	case FC_PT_real: {
		double x;
		FC_CHECK(!fc_parse_double(v, &x), FC_ERR_PARSE,
		         "%s%s.%s: '%s' is not a number", where, in->section,
		         in->key, v);
		FC_CHECK(x >= in->lo && x <= in->hi, FC_ERR_ARG,
		         "%s%s.%s = %g is out of range [%g, %g] (%s)", where,
		         in->section, in->key, x, in->lo, in->hi, in->unit);
		*(double *)base = x;
		break;
	}
	case FC_PT_int: {
		long x;
		FC_CHECK(!fc_parse_long(v, &x), FC_ERR_PARSE,
		         "%s%s.%s: '%s' is not an integer", where, in->section,
		         in->key, v);
		FC_CHECK((double)x >= in->lo && (double)x <= in->hi, FC_ERR_ARG,
		         "%s%s.%s = %ld is out of range [%g, %g]", where,
		         in->section, in->key, x, in->lo, in->hi);
		*(long *)base = x;
		break;
	}
	case FC_PT_bool: {
		int x;
		FC_CHECK(!parse_bool(v, &x), FC_ERR_PARSE,
		         "%s%s.%s: '%s' is not a boolean (yes/no)", where,
		         in->section, in->key, v);
		*(int *)base = x;
		break;
	}
	case FC_PT_str:
		FC_CHECK(strlen(v) < FC_PARAM_STRLEN, FC_ERR_ARG,
		         "%s%s.%s: value longer than %d characters", where,
		         in->section, in->key, FC_PARAM_STRLEN - 1);
		snprintf(base, FC_PARAM_STRLEN, "%s", v);
		break;
	case FC_PT_list: {
		size_t n = append ? strlen(base) : 0;
		size_t need = n + (n ? 1 : 0) + strlen(v) + 1;
		FC_CHECK(need <= FC_PARAM_LISTLEN, FC_ERR_ARG,
		         "%s%s.%s: list longer than %d characters", where,
		         in->section, in->key, FC_PARAM_LISTLEN - 1);
		if (!append)
			base[0] = '\0';
		snprintf(base + n, FC_PARAM_LISTLEN - n, "%s%s", n ? "\n" : "",
		         v);
		break;
	}
	}
	return FC_OK;
}

void fc_params_default(fc_params *p)
{
	memset(p, 0, sizeof *p);
	for (int i = 0; i < NTABLE; i++) {
		fc_status s = store(p, &table[i], table[i].def, "default ", 0);
		(void)s;
		/* A default that does not pass its own check is a bug in
		 * params.def; the unit test of params checks every one. */
	}
}

fc_status fc_params_set_value(fc_params *p, const char *section,
                              const char *key, const char *value,
                              const char *where, int origin)
{
	const fc_param_info *in = fc_params_find(section, key);
	if (!in) {
		FC_CHECK(fc_params_section_help(section), FC_ERR_ARG,
		         "%sunknown section [%s] (see `fruitcool help params`)",
		         where, section);
		return FC_FAIL(FC_ERR_ARG,
		               "%sunknown key '%s' in section [%s] (see "
		               "`fruitcool help params`)",
		               where, key, section);
	}
	int i = index_of(in);
	/* A list key repeated in the same file appends; --set replaces. */
	int append = in->type == FC_PT_list && origin == 1 && p->origin[i] == 1;
	FC_TRY(store(p, in, value, where, append));
	p->origin[i] = (unsigned char)origin;
	if (origin != 1)
		p->line[i] = 0;
	return FC_OK;
}

void fc_params_where(const fc_params *p, const char *section, const char *key,
                     char *buf, size_t n)
{
	const fc_param_info *in = fc_params_find(section, key);
	int i = in ? index_of(in) : -1;
	if (i >= 0 && p->origin[i] == 1 && p->line[i] > 0)
		snprintf(buf, n, "%s:%d: %s.%s", p->source[0] ? p->source : "case",
		         p->line[i], section, key);
	else if (i >= 0 && p->origin[i] == 2)
		snprintf(buf, n, "--set %s.%s", section, key);
	else
		snprintf(buf, n, "%s.%s", section, key);
}

/* ---------------------------------------------------------------- INI reading */

typedef struct load_ctx {
	fc_params *p;
	const char *name;
	int line;         /* current line, counted by the reader */
	fc_status status; /* first error */
	char msg[2048];
	/* source for the string reader */
	const char *text;
	/* for the file reader */
	FILE *fp;
} load_ctx;

static int on_entry(void *user, const char *section, const char *name,
                    const char *value)
{
	load_ctx *c = user;
	if (c->status != FC_OK)
		return 1; /* keep only the first error */
	if (!name) /* a section header: checked when its first key arrives */
		return 1;
	char where[600];
	snprintf(where, sizeof where, "%s:%d: ", c->name, c->line);
	if (!section[0]) {
		c->status = FC_FAIL(FC_ERR_PARSE,
		                    "%skey '%s' outside any [section]", where,
		                    name);
	} else {
		const fc_param_info *in = fc_params_find(section, name);
		int first = in && !(in->type == FC_PT_list &&
		                    c->p->origin[index_of(in)] == 1);
		c->status = fc_params_set_value(c->p, section, name, value,
		                                where, 1);
		/* a list remembers the line of its first entry */
		if (c->status == FC_OK && first)
			c->p->line[index_of(in)] = c->line;
	}
	if (c->status != FC_OK) {
		snprintf(c->msg, sizeof c->msg, "%s", fc_error_message());
		return 0;
	}
	return 1;
}

static char *read_file_line(char *str, int num, void *stream)
{
	load_ctx *c = stream;
	char *r = fgets(str, num, c->fp);
	if (r)
		c->line++;
	return r;
}

static char *read_string_line(char *str, int num, void *stream)
{
	load_ctx *c = stream;
	if (!*c->text)
		return NULL;
	int i = 0;
	while (i < num - 1 && c->text[0]) {
		char ch = *c->text++;
		str[i++] = ch;
		if (ch == '\n')
			break;
	}
	str[i] = '\0';
	c->line++;
	return str;
}

static fc_status finish_load(load_ctx *c, int rc)
{
	if (c->status != FC_OK)
		return FC_FAIL(c->status, "%s", c->msg);
	if (rc > 0)
		return FC_FAIL(FC_ERR_PARSE,
		               "%s:%d: malformed line (expected [section] or "
		               "key = value)",
		               c->name, rc);
	if (rc < 0)
		return FC_FAIL(FC_ERR_IO, "%s: cannot read", c->name);
	return FC_OK;
}

fc_status fc_params_load(fc_params *p, const char *path)
{
	load_ctx c;
	memset(&c, 0, sizeof c);
	c.p = p;
	c.name = path;
	c.fp = fopen(path, "r");
	FC_CHECK(c.fp, FC_ERR_IO, "%s: cannot open case file", path);
	int rc = ini_parse_stream(read_file_line, &c, on_entry, &c);
	fclose(c.fp);
	FC_TRY(finish_load(&c, rc));
	snprintf(p->source, sizeof p->source, "%s", path);
	return FC_OK;
}

fc_status fc_params_load_string(fc_params *p, const char *text,
                                const char *name)
{
	load_ctx c;
	memset(&c, 0, sizeof c);
	c.p = p;
	c.name = name;
	c.text = text;
	int rc = ini_parse_stream(read_string_line, &c, on_entry, &c);
	FC_TRY(finish_load(&c, rc));
	return FC_OK;
}

fc_status fc_params_set(fc_params *p, const char *assignment)
{
	char buf[FC_PARAM_LISTLEN + 256];
	FC_CHECK(strlen(assignment) < sizeof buf, FC_ERR_ARG,
	         "--set: assignment too long");
	snprintf(buf, sizeof buf, "%s", assignment);
	char *eq = strchr(buf, '=');
	char *dot = strchr(buf, '.');
	FC_CHECK(eq && dot && dot < eq, FC_ERR_ARG,
	         "--set %s: expected section.key=value", assignment);
	*eq = '\0';
	*dot = '\0';
	char where[300];
	snprintf(where, sizeof where, "--set %.250s: ", assignment);
	return fc_params_set_value(p, buf, dot + 1, eq + 1, where, 2);
}

/* ---------------------------------------------------------------- output */

void fc_params_format(const fc_params *p, const fc_param_info *in, char *out,
                      size_t n)
{
	const char *base = (const char *)p + in->offset;
	switch (in->type) {
	case FC_PT_real:
		snprintf(out, n, "%.17g", *(const double *)base);
		/* prefer the shortest text that reads back exactly */
		for (int prec = 1; prec < 17; prec++) {
			char t[64];
			snprintf(t, sizeof t, "%.*g", prec,
			         *(const double *)base);
			double back = strtod(t, NULL);
			if (!memcmp(&back, base, sizeof back)) {
				snprintf(out, n, "%s", t);
				break;
			}
		}
		break;
	case FC_PT_int:
		snprintf(out, n, "%ld", *(const long *)base);
		break;
	case FC_PT_bool:
		snprintf(out, n, "%s", *(const int *)base ? "yes" : "no");
		break;
	case FC_PT_str:
	case FC_PT_list:
		snprintf(out, n, "%s", base);
		break;
	}
}

static int in_list(const char *list, const char *name)
{
	if (!list)
		return 1;
	size_t n = strlen(name);
	for (const char *s = list; *s;) {
		const char *e = strchr(s, ',');
		size_t k = e ? (size_t)(e - s) : strlen(s);
		if (k == n && !strncmp(s, name, n))
			return 1;
		if (!e)
			break;
		s = e + 1;
	}
	return 0;
}

/* A comment of any length as "# " lines of at most ~100 characters (the
 * INI reader has a line limit), broken at spaces. */
static void write_comment(FILE *f, const char *a, const char *b)
{
	char buf[1024];
	snprintf(buf, sizeof buf, "%s%s", a, b);
	const char *s = buf;
	while (*s) {
		size_t n = strlen(s);
		if (n > 100) {
			size_t cut = 100;
			while (cut > 40 && s[cut] != ' ')
				cut--;
			n = cut;
		}
		fprintf(f, "# %.*s\n", (int)n, s);
		s += n;
		while (*s == ' ')
			s++;
	}
}

fc_status fc_params_write(const fc_params *p, FILE *f, const char *secs)
{
	char *val = fc_malloc(FC_PARAM_LISTLEN, 1);
	FC_CHECK(val, FC_ERR_NOMEM, "out of memory");
	const char *cur = "";
	fprintf(f, "# fruitcool %s effective configuration%s%s\n",
	        fc_version(), p->source[0] ? " of " : "", p->source);
	for (int i = 0; i < NTABLE; i++) {
		const fc_param_info *in = &table[i];
		if (!in_list(secs, in->section))
			continue;
		if (strcmp(cur, in->section)) {
			cur = in->section;
			fprintf(f, "\n[%s]\n", cur);
			write_comment(f, fc_params_section_help(cur), "");
		}
		fc_params_format(p, in, val, FC_PARAM_LISTLEN);
		char unit[96];
		snprintf(unit, sizeof unit, " [%s]%s", in->unit,
		         p->origin[i] == 0 ? "" :
		         p->origin[i] == 1 ? " (case file)" : " (--set)");
		write_comment(f, in->help, unit);
		if (in->type == FC_PT_list) {
			if (!val[0])
				fprintf(f, ";%s =\n", in->key);
			for (char *s = val; *s;) {
				char *e = strchr(s, '\n');
				if (e)
					*e = '\0';
				fprintf(f, "%s = %s\n", in->key, s);
				if (!e)
					break;
				s = e + 1;
			}
		} else {
			fprintf(f, "%s = %s\n", in->key, val);
		}
	}
	fc_free(val);
	return ferror(f) ? FC_FAIL(FC_ERR_IO, "write error") : FC_OK;
}

static const char *type_name(fc_param_type t)
{
	static const char *const n[] = {"real", "int", "bool", "str", "list"};
	return n[t];
}

void fc_params_help(FILE *f, int markdown)
{
	const char *cur = "";
	if (markdown)
		fprintf(f, "| key | type | default | unit | range | meaning |\n"
		           "| --- | --- | --- | --- | --- | --- |\n");
	for (int i = 0; i < NTABLE; i++) {
		const fc_param_info *in = &table[i];
		char range[64] = "";
		if (in->type == FC_PT_real)
			snprintf(range, sizeof range, "%g .. %g", in->lo, in->hi);
		else if (in->type == FC_PT_int)
			snprintf(range, sizeof range, "%.0f .. %.0f", in->lo,
			         in->hi);
		if (markdown) {
			fprintf(f, "| `%s.%s` | %s | `%s` | %s | %s | %s |\n",
			        in->section, in->key, type_name(in->type),
			        in->def, in->unit, range, in->help);
			continue;
		}
		if (strcmp(cur, in->section)) {
			cur = in->section;
			fprintf(f, "%s[%s]  %s\n", i ? "\n" : "", cur,
			        fc_params_section_help(cur));
		}
		int unit = in->unit[0] && strcmp(in->unit, "-");
		fprintf(f, "  %-22s %-4s  default %-12s %s%s%s%s\n", in->key,
		        type_name(in->type), in->def[0] ? in->def : "\"\"",
		        in->help, unit ? " [" : "", unit ? in->unit : "",
		        unit ? "]" : "");
		if (range[0])
			fprintf(f, "  %-22s       range %s\n", "", range);
	}
}

uint64_t fc_params_hash(const fc_params *p, const char *secs)
{
	return fc_params_hash_skip(p, secs, NULL);
}

uint64_t fc_params_hash_skip(const fc_params *p, const char *secs,
                             const char *skip)
{
	/* Hash the stored bytes, not formatted text: exact and allocation-free. */
	uint64_t h = FC_HASH_INIT;
	for (int i = 0; i < NTABLE; i++) {
		const fc_param_info *in = &table[i];
		if (!in_list(secs, in->section))
			continue;
		if (skip) {
			char name[128];
			snprintf(name, sizeof name, "%s.%s", in->section, in->key);
			if (in_list(skip, name))
				continue;
		}
		const char *base = (const char *)p + in->offset;
		h = fc_hash_str(h, in->section);
		h = fc_hash_str(h, in->key);
		switch (in->type) {
		case FC_PT_real:
			h = fc_hash_bytes(h, base, sizeof(double));
			break;
		case FC_PT_int:
			h = fc_hash_bytes(h, base, sizeof(long));
			break;
		case FC_PT_bool:
			h = fc_hash_bytes(h, base, sizeof(int));
			break;
		case FC_PT_str:
		case FC_PT_list:
			h = fc_hash_str(h, base);
			break;
		}
	}
	return h;
}
