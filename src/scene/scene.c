/* Scenes: a package and placed bodies, as one text file. */
#include "fruitcool/scene.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define SCENE_MAGIC "fruitcool-scene"

fc_status fc_scene_create(const fc_package *pkg, fc_scene **out)
{
	*out = NULL;
	fc_scene *s;
	FC_CALLOC(s, 1);
	fc_status st = fc_package_copy(pkg, &s->pkg);
	if (st != FC_OK) {
		fc_free(s);
		return st;
	}
	*out = s;
	return FC_OK;
}

void fc_scene_destroy(fc_scene **s)
{
	if (!s || !*s)
		return;
	fc_package_destroy(&(*s)->pkg);
	fc_shape_db_destroy(&(*s)->db);
	fc_free((*s)->body);
	fc_free(*s);
	*s = NULL;
}

fc_status fc_scene_add(fc_scene *s, const fc_scene_body *b)
{
	fc_scene_body *nb = fc_realloc(s->body, (size_t)s->n + 1, sizeof *nb);
	FC_CHECK(nb, FC_ERR_NOMEM, "out of memory");
	s->body = nb;
	s->body[s->n++] = *b;
	return FC_OK;
}

static const char *shape_name(fc_hole_shape h)
{
	return h == FC_HOLE_CIRCLE ? "circle" : h == FC_HOLE_SLOT ? "slot" : "rect";
}

fc_status fc_scene_write(const fc_scene *s, const char *path)
{
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	FILE *o = f.fp;
	const fc_package *p = s->pkg;
	fprintf(o, "%s 1\n# package and bodies for the CFD; SI units, angles in "
	           "radians\n",
	        SCENE_MAGIC);
	fprintf(o, "package %s\n", p->name[0] ? p->name : "custom");
	fprintf(o, "box %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", p->lo.x,
	        p->lo.y, p->lo.z, p->hi.x, p->hi.y, p->hi.z, p->board);
	fprintf(o, "lid %d\n", p->wall[FC_WALL_LID].present);
	for (int w = 0; w < FC_WALL_COUNT; w++)
		for (int k = 0; k < p->wall[w].nholes; k++) {
			const fc_hole *h = &p->wall[w].holes[k];
			fprintf(o, "hole %s %s %.17g %.17g %.17g %.17g %.17g\n",
			        fc_wall_name(w), shape_name(h->shape), h->u, h->v,
			        h->w, h->h, h->angle);
		}
	fprintf(o, "shapes %s\n", s->shapes[0] ? s->shapes : "-");
	fprintf(o, "bodies %d\n", s->n);
	fprintf(o, "# body id shape kind radius cx cy cz qw qx qy qz\n");
	for (int i = 0; i < s->n; i++) {
		const fc_scene_body *b = &s->body[i];
		fprintf(o, "body %d %d %s %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
		           "%.17g\n",
		        b->id, b->shape, b->kind == FC_BODY_SPHERE ? "sphere" : "mesh",
		        b->radius, b->c.x, b->c.y, b->c.z, b->q.w, b->q.x, b->q.y,
		        b->q.z);
	}
	fprintf(o, "end\n");
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
}

typedef struct rd {
	const char *path;
	int line;
} rd;

static fc_status bad(const rd *r, const char *fmt, ...) FC_PRINTF(2, 3);
static fc_status bad(const rd *r, const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	return fc_error_set(FC_ERR_PARSE, __FILE__, __LINE__, "fc_scene_read",
	                    "%s:%d: %s", r->path, r->line, msg);
}

static int nums(const char *s, double *v, int n)
{
	for (int i = 0; i < n; i++) {
		char *e;
		errno = 0;
		v[i] = strtod(s, &e);
		if (e == s || errno || !isfinite(v[i]))
			return -1;
		s = e;
	}
	while (*s == ' ' || *s == '\t')
		s++;
	return *s ? -1 : 0;
}

fc_status fc_scene_read(const char *path, fc_scene **out)
{
	*out = NULL;
	char *text;
	FC_TRY(fc_file_read_all(path, &text, NULL));
	rd r = {path, 0};
	fc_status st = FC_OK;
	fc_package *pkg = NULL;
	fc_scene *s = NULL;
	int nbody = -1, ended = 0, have_box = 0, magic = 0;
	FC_CALLOC(pkg, 1);
	for (char *ln = text; ln && *ln && st == FC_OK && !ended;) {
		char *e = strchr(ln, '\n');
		if (e)
			*e = '\0';
		r.line++;
		char *p = ln;
		ln = e ? e + 1 : NULL;
		while (*p == ' ' || *p == '\t')
			p++;
		size_t L = strlen(p);
		while (L && (p[L - 1] == '\r' || p[L - 1] == ' '))
			p[--L] = '\0';
		if (!*p || *p == '#')
			continue;
		char key[32];
		int off = 0;
		if (sscanf(p, "%31s %n", key, &off) < 1) {
			st = bad(&r, "unreadable line");
			break;
		}
		const char *rest = p + off;
		if (!magic) {
			if (strcmp(key, SCENE_MAGIC) || strcmp(rest, "1")) {
				st = bad(&r, "not a fruitcool scene file (expected '%s 1')",
				         SCENE_MAGIC);
				break;
			}
			magic = 1;
			continue;
		}
		if (!strcmp(key, "package")) {
			snprintf(pkg->name, sizeof pkg->name, "%s", rest);
		} else if (!strcmp(key, "box")) {
			double v[7];
			if (nums(rest, v, 7) || v[6] <= 0 || v[3] <= v[0] ||
			    v[4] <= v[1] || v[5] <= v[2]) {
				st = bad(&r, "box: expected LO_X LO_Y LO_Z HI_X HI_Y HI_Z "
				             "BOARD with HI > LO and BOARD > 0");
				break;
			}
			int lid = pkg->wall[FC_WALL_LID].present;
			pkg->lo = fc_v3(v[0], v[1], v[2]);
			st = fc_package_set_box(pkg, v[3] - v[0], v[4] - v[1],
			                        v[5] - v[2], v[6]);
			if (st != FC_OK) {
				fc_error_prefix("%s:%d: ", path, r.line);
				break;
			}
			fc_package_set_lid(pkg, lid);
			have_box = 1;
		} else if (!strcmp(key, "lid")) {
			if (!have_box) {
				st = bad(&r, "'lid' before 'box'");
				break;
			}
			fc_package_set_lid(pkg, !strcmp(rest, "1"));
		} else if (!strcmp(key, "hole")) {
			char wn[16], sn[16];
			double v[5];
			int o2 = 0;
			if (!have_box || sscanf(rest, "%15s %15s %n", wn, sn, &o2) < 2 ||
			    nums(rest + o2, v, 5)) {
				st = bad(&r, "hole: expected WALL SHAPE U V W H ANGLE "
				             "after the box");
				break;
			}
			int w = fc_wall_from_name(wn);
			fc_hole h = {FC_HOLE_RECT, v[0], v[1], v[2], v[3], v[4]};
			if (!strcmp(sn, "circle"))
				h.shape = FC_HOLE_CIRCLE;
			else if (!strcmp(sn, "slot"))
				h.shape = FC_HOLE_SLOT;
			else if (strcmp(sn, "rect"))
				w = -1;
			if (w < 0) {
				st = bad(&r, "hole: unknown wall '%s' or shape '%s'", wn,
				         sn);
				break;
			}
			st = fc_package_add_hole(pkg, w, &h);
		} else if (!strcmp(key, "shapes")) {
			if (fc_scene_create(pkg, &s) != FC_OK && !s) {
				st = fc_error_code();
				break;
			}
			snprintf(s->shapes, sizeof s->shapes, "%s",
			         strcmp(rest, "-") ? rest : "");
		} else if (!strcmp(key, "bodies")) {
			long n;
			if (!s || fc_parse_long(rest, &n) || n < 0 || n > 100000000) {
				st = bad(&r, "bodies: a count after 'shapes'");
				break;
			}
			nbody = (int)n;
			s->body = fc_calloc((size_t)(n ? n : 1), sizeof *s->body);
			if (!s->body) {
				st = FC_FAIL(FC_ERR_NOMEM, "out of memory");
				break;
			}
		} else if (!strcmp(key, "body")) {
			int id, shape, o2 = 0;
			char kind[16];
			double v[8];
			if (nbody < 0 ||
			    sscanf(rest, "%d %d %15s %n", &id, &shape, kind, &o2) < 3 ||
			    nums(rest + o2, v, 8)) {
				st = bad(&r, "body: expected ID SHAPE KIND RADIUS CX CY CZ "
				             "QW QX QY QZ after 'bodies'");
				break;
			}
			if (s->n >= nbody) {
				st = bad(&r, "more bodies than the %d announced", nbody);
				break;
			}
			fc_scene_body b;
			b.id = id;
			b.shape = shape;
			b.kind = !strcmp(kind, "sphere") ? FC_BODY_SPHERE : FC_BODY_MESH;
			if (strcmp(kind, "sphere") && strcmp(kind, "mesh")) {
				st = bad(&r, "body kind '%s': mesh or sphere", kind);
				break;
			}
			double qn = sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
			if (!(v[0] > 0) || fabs(qn - 1) > 1e-6 ||
			    (b.kind == FC_BODY_MESH && shape < 1)) {
				st = bad(&r, "body %d: radius must be positive, the "
				             "quaternion of unit length, the shape >= 1",
				         id);
				break;
			}
			b.radius = v[0];
			b.c = fc_v3(v[1], v[2], v[3]);
			/* written unit quaternions read back bit for bit */
			b.q = (fc_quat){v[4], v[5], v[6], v[7]};
			if (fabs(qn - 1) > 1e-14)
				b.q = fc_quat_normalize(b.q);
			s->body[s->n++] = b;
		} else if (!strcmp(key, "end")) {
			ended = 1;
		} else {
			st = bad(&r, "unknown keyword '%s'", key);
		}
	}
	if (st == FC_OK && !magic)
		st = bad(&r, "empty file: not a fruitcool scene");
	if (st == FC_OK && (!s || nbody < 0))
		st = bad(&r, "incomplete scene: 'shapes' and 'bodies' are missing");
	if (st == FC_OK && !ended)
		st = bad(&r, "unexpected end of file (no 'end'): truncated?");
	if (st == FC_OK && s->n != nbody)
		st = bad(&r, "%d bodies announced, %d found", nbody, s->n);
	if (st == FC_OK) {
		/* the package of the scene is the one read (holes included) */
		fc_package_destroy(&s->pkg);
		st = fc_package_copy(pkg, &s->pkg);
	}
	if (st == FC_OK)
		st = fc_package_check(s->pkg);
	if (st == FC_OK) {
		const char *sl = strrchr(path, '/');
		if (sl)
			snprintf(s->dir, sizeof s->dir, "%.*s", (int)(sl - path), path);
		else
			snprintf(s->dir, sizeof s->dir, ".");
	}
	fc_package_destroy(&pkg);
	fc_free(text);
	if (st != FC_OK) {
		fc_scene_destroy(&s);
		return st;
	}
	*out = s;
	return FC_OK;
}

fc_status fc_scene_load_shapes(fc_scene *s)
{
	if (s->db)
		return FC_OK;
	int need = 0;
	for (int i = 0; i < s->n; i++)
		need |= s->body[i].kind == FC_BODY_MESH;
	if (!need)
		return FC_OK;
	FC_CHECK(s->shapes[0], FC_ERR_ARG,
	         "the scene has mesh bodies but names no shape database");
	char dir[4096];
	FC_TRY(fc_path_join(dir, sizeof dir, s->dir, s->shapes));
	FC_TRY(fc_shape_db_load(dir, 845.0, &s->db));
	for (int i = 0; i < s->n; i++)
		if (s->body[i].kind == FC_BODY_MESH)
			FC_CHECK(s->body[i].shape <= s->db->n, FC_ERR_ARG,
			         "body %d uses shape %d; the database %s has %d",
			         s->body[i].id, s->body[i].shape, dir, s->db->n);
	return FC_OK;
}

fc_status fc_scene_body_mesh(const fc_scene *s, int i, int level,
                             fc_mesh **out)
{
	*out = NULL;
	const fc_scene_body *b = &s->body[i];
	if (b->kind == FC_BODY_SPHERE) {
		FC_TRY(fc_shape_mesh_sphere(b->radius, level, out));
	} else {
		FC_CHECK(s->db, FC_ERR_ARG, "shapes are not loaded");
		FC_TRY(fc_mesh_copy(s->db->mesh[b->shape - 1], out));
		fc_mesh_transform(*out, 1.0, b->q, fc_v3(0, 0, 0));
	}
	fc_mesh_transform(*out, 1.0, fc_quat_identity(), b->c);
	return FC_OK;
}

fc_status fc_scene_mesh(const fc_scene *s, int level, fc_mesh **out)
{
	FC_TRY(fc_mesh_create(0, 0, out));
	for (int i = 0; i < s->n; i++) {
		fc_mesh *m;
		fc_status st = fc_scene_body_mesh(s, i, level, &m);
		if (st == FC_OK)
			st = fc_mesh_append(*out, m, fc_quat_identity(), fc_v3(0, 0, 0));
		fc_mesh_destroy(&m);
		if (st != FC_OK) {
			fc_mesh_destroy(out);
			return st;
		}
	}
	return FC_OK;
}

/* Volume of the lens where two spheres of radii R, r at distance d meet. */
static double lens_volume(double R, double r, double d)
{
	double h = R + r - d;
	if (h <= 0)
		return 0;
	if (d <= fabs(R - r)) { /* one inside the other */
		double m = fmin(R, r);
		return 4.0 / 3.0 * FC_PI * m * m * m;
	}
	return FC_PI * h * h *
	       (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) /
	       (12 * d);
}

fc_status fc_scene_sphere_overlaps(const fc_scene *s, fc_scene_overlaps *o)
{
	memset(o, 0, sizeof *o);
	fc_vec3 lo, hi;
	fc_package_inner(s->pkg, &lo, &hi);
	for (int i = 0; i < s->n; i++) {
		const fc_scene_body *a = &s->body[i];
		if (a->kind != FC_BODY_SPHERE)
			continue;
		double R = a->radius;
		o->volume += 4.0 / 3.0 * FC_PI * R * R * R;
		o->area += 4.0 * FC_PI * R * R;
		for (int j = i + 1; j < s->n; j++) {
			const fc_scene_body *b = &s->body[j];
			if (b->kind != FC_BODY_SPHERE)
				continue;
			double d = fc_v3_norm(fc_v3_sub(a->c, b->c));
			double h = R + b->radius - d;
			if (h > 0) {
				o->pairs++;
				o->max_pair = fmax(o->max_pair, h);
				o->v_lens += lens_volume(R, b->radius, d);
			}
		}
		/* the six inner faces (the lid only when present) */
		const double dist[6] = {a->c.x - lo.x, hi.x - a->c.x, a->c.y - lo.y,
		                        hi.y - a->c.y, a->c.z - lo.z, hi.z - a->c.z};
		for (int w = 0; w < 6; w++) {
			if (w == FC_WALL_LID && !s->pkg->wall[w].present)
				continue;
			double h = R - dist[w];
			if (h > 0) {
				o->walls++;
				o->max_wall = fmax(o->max_wall, h);
				o->v_caps += FC_PI * h * h * (3 * R - h) / 3.0;
			}
		}
	}
	o->volume -= o->v_lens + o->v_caps;
	return FC_OK;
}
