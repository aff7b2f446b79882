/* Shape databases: N fruit drawn from a model, as STL files and a table. */
#include "shape/shape_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

typedef struct db_item {
	fc_shape_metrics mt;
	fc_sample_stats ss;
	fc_status st;
	char msg[512];
} db_item;

static fc_status make_one(const fc_shape_model *m, const fc_shape_db_opts *o,
                          const char *dir, int id, db_item *it)
{
	fc_mesh *mesh = NULL;
	FC_TRY(fc_shape_model_sample(m, o->seed, (uint64_t)id, o->level, NULL,
	                             &mesh, &it->mt, &it->ss));
	/* Users and the DEM want the centroid at the origin. */
	fc_mesh_transform(mesh, 1.0, fc_quat_identity(),
	                  fc_v3_scale(it->mt.centroid, -1));
	fc_status st = FC_OK;
	if (o->write_meshes) {
		char name[32], path[4096], header[160];
		snprintf(name, sizeof name, "%04d.stl", id + 1);
		st = fc_path_join(path, sizeof path, dir, name);
		snprintf(header, sizeof header, "fruitcool %s shape %d seed %llu [m]",
		         m->cultivar, id + 1, (unsigned long long)o->seed);
		if (st == FC_OK)
			st = fc_stl_write(mesh, path, header);
	}
	fc_mesh_destroy(&mesh);
	return st;
}

static void range_of(const db_item *it, int n, size_t off, fc_stat_range *r,
                     double *tmp)
{
	for (int i = 0; i < n; i++)
		tmp[i] = *(const double *)((const char *)&it[i].mt + off);
	*r = fc_stat_range_of(tmp, n);
}

fc_status fc_shape_db_generate(const fc_shape_model *m,
                               const fc_shape_db_opts *o, const char *dir,
                               fc_shape_db_stats *stats)
{
	FC_CHECK(o->count >= 1, FC_ERR_ARG, "count must be at least 1 (got %d)",
	         o->count);
	FC_CHECK(o->level >= 1 && o->level <= 7, FC_ERR_ARG,
	         "resolution %d outside [1, 7]", o->level);
	FC_TRY(fc_mkdir_p(dir));
	double t0 = fc_time_now();
	db_item *it = fc_calloc((size_t)o->count, sizeof *it);
	double *tmp = fc_malloc((size_t)o->count, sizeof *tmp);
	if (!it || !tmp) {
		fc_free(it);
		fc_free(tmp);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	fc_progress pr;
	fc_progress_begin(&pr, "shapes", o->count, "fruit");
	int done = 0, stop = 0;
	/* Each fruit has its own random stream (seed, id): the database does
	 * not depend on the number of threads. */
#pragma omp parallel for schedule(dynamic, 1)
	for (int i = 0; i < o->count; i++) {
		int skip;
#pragma omp atomic read
		skip = stop;
		if (skip)
			continue;
		fc_error_clear();
		it[i].st = make_one(m, o, dir, i, &it[i]);
		if (it[i].st != FC_OK)
			snprintf(it[i].msg, sizeof it[i].msg, "%s",
			         fc_error_message());
		int d;
#pragma omp atomic capture
		d = ++done;
		if (fc_interrupt_requested()) {
#pragma omp atomic write
			stop = 1;
		}
#ifdef FC_HAVE_OPENMP
		if (omp_get_thread_num() == 0)
#endif
			fc_progress_update(&pr, d, NULL);
	}
	pr.done = done;
	fc_progress_end(&pr, NULL);
	fc_status st = FC_OK;
	for (int i = 0; i < o->count; i++)
		if (it[i].st != FC_OK) {
			st = FC_FAIL(it[i].st, "shape %d: %s", i + 1, it[i].msg);
			break;
		}
	if (st == FC_OK && stop)
		st = FC_FAIL(FC_ERR_INTERRUPTED,
		             "shape generation interrupted after %d of %d fruit; "
		             "run it again to redo it",
		             done, o->count);
	if (st != FC_OK)
		goto done;

	/* The table, then the model: written last, so that a complete
	 * shapes.csv means a complete database. */
	char path[4096];
	FC_TRY_GOTO(st, fc_path_join(path, sizeof path, dir, "model.shm"), done);
	FC_TRY_GOTO(st, fc_shape_model_write(m, path), done);
	FC_TRY_GOTO(st, fc_path_join(path, sizeof path, dir, "shapes.csv"), done);
	fc_file f;
	FC_TRY_GOTO(st, fc_file_open(&f, path, 0), done);
	fprintf(f.fp, "id,stl,volume_m3,area_m2,deq_m,height_m,width_m,mass_kg,"
	              "area_per_volume_1_m,aspect,dsauter_m\n");
	for (int i = 0; i < o->count; i++) {
		const fc_shape_metrics *x = &it[i].mt;
		fprintf(f.fp, "%d,%04d.stl,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,"
		              "%.6f,%.9e\n",
		        i + 1, i + 1, x->volume, x->area, x->deq, x->height,
		        x->width, x->mass, x->area_per_volume, x->aspect,
		        x->dsauter);
	}
	FC_TRY_GOTO(st, fc_file_commit(&f), done);

	if (stats) {
		memset(stats, 0, sizeof *stats);
		stats->count = o->count;
		for (int i = 0; i < o->count; i++) {
			fc_sample_stats *a = &stats->sampling, *b = &it[i].ss;
			a->draws += b->draws;
			a->rejected += b->rejected;
			a->rej_radius += b->rej_radius;
			a->rej_volume += b->rej_volume;
			a->rej_aspect += b->rej_aspect;
			a->rej_apv += b->rej_apv;
			a->rej_rmin += b->rej_rmin;
		}
		range_of(it, o->count, offsetof(fc_shape_metrics, volume),
		         &stats->volume, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, deq),
		         &stats->deq, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, mass),
		         &stats->mass, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, aspect),
		         &stats->aspect, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, area_per_volume),
		         &stats->area_per_volume, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, height),
		         &stats->height, tmp);
		range_of(it, o->count, offsetof(fc_shape_metrics, width),
		         &stats->width, tmp);
		stats->wall_s = fc_time_now() - t0;
	}
done:
	fc_free(it);
	fc_free(tmp);
	return st;
}

/* ---------------------------------------------------------------- reading */

void fc_shape_db_destroy(fc_shape_db **db)
{
	if (!db || !*db)
		return;
	for (int i = 0; i < (*db)->n; i++)
		fc_mesh_destroy(&(*db)->mesh[i]);
	fc_free((*db)->mesh);
	fc_free((*db)->mt);
	fc_free(*db);
	*db = NULL;
}

/* Split a CSV line in place; returns the number of fields. */
static int csv_split(char *s, char **f, int max)
{
	int n = 0;
	while (n < max) {
		f[n++] = s;
		char *c = strchr(s, ',');
		if (!c)
			break;
		*c = '\0';
		s = c + 1;
	}
	for (int i = 0; i < n; i++) {
		char *e = f[i] + strlen(f[i]);
		while (e > f[i] && (e[-1] == '\r' || e[-1] == ' ' || e[-1] == '\n'))
			*--e = '\0';
		while (*f[i] == ' ')
			f[i]++;
	}
	return n;
}

fc_status fc_shape_db_load(const char *dir, double density, fc_shape_db **out)
{
	*out = NULL;
	char path[4096];
	FC_TRY(fc_path_join(path, sizeof path, dir, "shapes.csv"));
	char *text;
	fc_status st = fc_file_read_all(path, &text, NULL);
	if (st != FC_OK) {
		fc_error_clear();
		return FC_FAIL(FC_ERR_IO,
		               "%s: not a shape database (no readable shapes.csv; "
		               "make one with `fruitcool shape generate`)",
		               dir);
	}
	fc_shape_db *db = fc_calloc(1, sizeof *db);
	if (!db) {
		fc_free(text);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	snprintf(db->dir, sizeof db->dir, "%s", dir);
	db->density = density;
	snprintf(db->cultivar, sizeof db->cultivar, "unknown");
	char mpath[4096];
	if (fc_path_join(mpath, sizeof mpath, dir, "model.shm") == FC_OK &&
	    fc_path_exists(mpath)) {
		fc_shape_model *m;
		FC_TRY_GOTO(st, fc_shape_model_read(mpath, &m), fail);
		db->density = m->density;
		snprintf(db->cultivar, sizeof db->cultivar, "%s", m->cultivar);
		fc_shape_model_destroy(&m);
	}
	FC_CHECK_GOTO(st, db->density > 0, FC_ERR_ARG, fail,
	              "%s: no model.shm and no density given", dir);
	int cap = 0, line = 0, col_stl = -1;
	char *s = text;
	while (s && *s) {
		char *e = strchr(s, '\n');
		if (e)
			*e = '\0';
		line++;
		char *f[32];
		int nf = csv_split(s, f, 32);
		s = e ? e + 1 : NULL;
		if (line == 1) {
			for (int i = 0; i < nf; i++)
				if (!strcmp(f[i], "stl"))
					col_stl = i;
			FC_CHECK_GOTO(st, col_stl >= 0 && !strcmp(f[0], "id"),
			              FC_ERR_PARSE, fail,
			              "%s:1: header must start with 'id' and have "
			              "an 'stl' column",
			              path);
			continue;
		}
		if (nf == 1 && !f[0][0])
			continue; /* blank line */
		FC_CHECK_GOTO(st, nf > col_stl, FC_ERR_PARSE, fail,
		              "%s:%d: %d fields, expected at least %d", path,
		              line, nf, col_stl + 1);
		FC_CHECK_GOTO(st, db->n < 1000000, FC_ERR_PARSE, fail,
		              "%s:%d: too many shapes", path, line);
		if (db->n == cap) {
			cap = cap ? 2 * cap : 128;
			fc_mesh **nm = fc_realloc(db->mesh, (size_t)cap, sizeof *nm);
			FC_CHECK_GOTO(st, nm, FC_ERR_NOMEM, fail, "out of memory");
			db->mesh = nm;
			fc_shape_metrics *nt = fc_realloc(db->mt, (size_t)cap,
			                                  sizeof *nt);
			FC_CHECK_GOTO(st, nt, FC_ERR_NOMEM, fail, "out of memory");
			db->mt = nt;
		}
		char spath[4096];
		FC_TRY_GOTO(st, fc_path_join(spath, sizeof spath, dir, f[col_stl]),
		            fail);
		fc_mesh *m = NULL;
		st = fc_stl_read(spath, 0, &m);
		if (st == FC_OK)
			st = fc_mesh_require_closed(m, spath);
		if (st == FC_OK)
			st = fc_shape_metrics_of_mesh(m, db->density, &db->mt[db->n]);
		if (st != FC_OK) {
			fc_mesh_destroy(&m);
			fc_error_prefix("%s:%d: ", path, line);
			goto fail;
		}
		db->mesh[db->n++] = m;
	}
	FC_CHECK_GOTO(st, db->n > 0, FC_ERR_PARSE, fail, "%s: no shapes listed",
	              path);
	fc_free(text);
	*out = db;
	return FC_OK;
fail:
	fc_free(text);
	fc_shape_db_destroy(&db);
	return st;
}
