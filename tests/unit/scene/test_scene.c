/* Scene files and sphere lists: round trips and malformed input. */
#include "fc_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fruitcool/package.h"
#include "fruitcool/scene.h"
#include "fruitcool/study.h"

static void write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
}

static void test_roundtrip(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("supervent", &p));
	fc_package_set_lid(p, 1);
	fc_scene *s;
	FC_ASSERT_OK(fc_scene_create(p, &s));
	snprintf(s->shapes, sizeof s->shapes, "shapes");
	fc_scene_body b = {1, 3, FC_BODY_MESH, 0.0388, fc_v3(0.1, 0.1, 0.05),
	                   fc_quat_from_axis_angle(fc_v3(0, 0, 1), 0.3)};
	FC_ASSERT_OK(fc_scene_add(s, &b));
	b.id = 2;
	b.kind = FC_BODY_SPHERE;
	b.c = fc_v3(0.2, 0.15, 0.05);
	FC_ASSERT_OK(fc_scene_add(s, &b));
	const char *dir = fc_test_dir("scene");
	char path[600], path2[600];
	snprintf(path, sizeof path, "%s/a.fcs", dir);
	snprintf(path2, sizeof path2, "%s/b.fcs", dir);
	FC_ASSERT_OK(fc_scene_write(s, path));
	fc_scene *r;
	FC_ASSERT_OK(fc_scene_read(path, &r));
	assert_int_equal(r->n, 2);
	assert_int_equal(r->body[0].shape, 3);
	assert_int_equal(r->body[1].kind, FC_BODY_SPHERE);
	assert_true(r->pkg->wall[FC_WALL_LID].present);
	assert_int_equal(r->pkg->wall[FC_WALL_XLO].nholes, 4);
	assert_string_equal(r->shapes, "shapes");
	FC_ASSERT_OK(fc_scene_write(r, path2));
	char *x, *y;
	FC_ASSERT_OK(fc_file_read_all(path, &x, NULL));
	FC_ASSERT_OK(fc_file_read_all(path2, &y, NULL));
	assert_string_equal(x, y);
	fc_free(x);
	fc_free(y);
	/* a sphere body meshes without a database */
	fc_mesh *m;
	FC_ASSERT_OK(fc_scene_body_mesh(r, 1, 2, &m));
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	FC_ASSERT_CLOSE(mp.centroid.x, 0.2, 0, 1e-9);
	fc_mesh_destroy(&m);
	fc_scene_overlaps ov;
	FC_ASSERT_OK(fc_scene_sphere_overlaps(r, &ov));
	FC_ASSERT_CLOSE(ov.volume + ov.v_caps, 4.0 / 3 * FC_PI * pow(0.0388, 3), 1e-12, 0);
	assert_int_equal(ov.walls, 0);
	fc_scene_destroy(&s);
	fc_scene_destroy(&r);
	fc_package_destroy(&p);
}

static void test_overlaps(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("open-box", &p));
	fc_scene *s;
	FC_ASSERT_OK(fc_scene_create(p, &s));
	/* two spheres overlapping by 4 mm and one cutting the floor by 2 mm */
	fc_scene_body a = {1, 0, FC_BODY_SPHERE, 0.04, fc_v3(0.1, 0.15, 0.1),
	                   fc_quat_identity()};
	fc_scene_body b = a, c = a;
	b.id = 2;
	b.c = fc_v3(0.176, 0.15, 0.1);
	c.id = 3;
	c.c = fc_v3(0.3, 0.15, 0.005 + 0.038);
	FC_ASSERT_OK(fc_scene_add(s, &a));
	FC_ASSERT_OK(fc_scene_add(s, &b));
	FC_ASSERT_OK(fc_scene_add(s, &c));
	fc_scene_overlaps ov;
	FC_ASSERT_OK(fc_scene_sphere_overlaps(s, &ov));
	assert_int_equal(ov.pairs, 1);
	assert_int_equal(ov.walls, 1);
	FC_ASSERT_CLOSE(ov.max_pair, 0.004, 1e-9, 0);
	FC_ASSERT_CLOSE(ov.max_wall, 0.002, 1e-9, 0);
	/* lens of two equal spheres: pi h^2 (6R - h) / 12 with h = 2R - d */
	double h = 0.004, R = 0.04;
	FC_ASSERT_CLOSE(ov.v_lens, FC_PI * h * h * (6 * R - h) / 12, 1e-9, 0);
	fc_scene_destroy(&s);
	fc_package_destroy(&p);
}

static void test_malformed(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("scene");
	char path[600];
	snprintf(path, sizeof path, "%s/bad.fcs", dir);
	fc_scene *s = NULL;
	write_text(path, "");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE, "empty file");
	write_text(path, "solid x\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE,
	                "bad.fcs:1: not a fruitcool scene");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 -1 0.005\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE, "bad.fcs:2: box");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 0.27 0.005\nlid 0\n"
	                 "shapes -\nbodies 2\nbody 1 0 sphere 0.04 0.1 0.1 0.1 1 0 0 0\n"
	                 "end\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE,
	                "2 bodies announced, 1 found");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 0.27 0.005\nlid 0\n"
	                 "shapes -\nbodies 1\nbody 1 0 sphere 0.04 0.1 0.1 0.1 1 0 0 0\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE, "truncated");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 0.27 0.005\nlid 0\n"
	                 "shapes -\nbodies 1\nbody 1 0 sphere 0.04 0.1 0.1 nan 1 0 0 0\n"
	                 "end\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE, "bad.fcs:6: body");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 0.27 0.005\n"
	                 "hole x- circle 0.01 0.01 0.05 0.05 0\nshapes -\nbodies 0\nend\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_ARG, "extends beyond");
	write_text(path, "fruitcool-scene 1\nbox 0 0 0 0.4 0.3 0.27 0.005\nwat 3\n");
	FC_ASSERT_FAILS(fc_scene_read(path, &s), FC_ERR_PARSE,
	                "bad.fcs:3: unknown keyword 'wat'");
	assert_null(s);
}

static void test_sphere_list(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("scene");
	char path[600];
	snprintf(path, sizeof path, "%s/s.txt", dir);
	int n;
	double *d;
	fc_vec3 *c;
	write_text(path, "# id d x y z\n1 0.08 0.1 0.1 0.3\n\n2 0.07 0.2 0.1 0.3 # two\n");
	FC_ASSERT_OK(fc_study_read_spheres(path, &n, &d, &c));
	assert_int_equal(n, 2);
	FC_ASSERT_CLOSE(d[1], 0.07, 0, 0);
	FC_ASSERT_CLOSE(c[1].x, 0.2, 0, 0);
	fc_free(d);
	fc_free(c);
	write_text(path, "1 0.08 0.1 0.1\n");
	FC_ASSERT_FAILS(fc_study_read_spheres(path, &n, &d, &c), FC_ERR_PARSE,
	                "s.txt:1: expected 'id d x y z'");
	write_text(path, "1 80 0.1 0.1 0.1\n");
	FC_ASSERT_FAILS(fc_study_read_spheres(path, &n, &d, &c), FC_ERR_PARSE,
	                "millimetres");
	write_text(path, "# nothing\n");
	FC_ASSERT_FAILS(fc_study_read_spheres(path, &n, &d, &c), FC_ERR_PARSE,
	                "no spheres");
	FC_ASSERT_FAILS(fc_study_read_spheres("/nonexistent.txt", &n, &d, &c),
	                FC_ERR_IO, "/nonexistent.txt");
}

/* The study's grid puts nodes on the boards' faces and the vents' edges:
 * the cells whose centres lie in a Supervent slot span exactly its width,
 * and the board cells exactly its thickness, on a coarse and a fine grid
 * (with uniform cells, 0.27 m / 123 = 2.195 mm, the 10 mm slots took five
 * rows, 10.98 mm, and on 0.27 m / 34 = 7.94 mm cells one row). */
static double open_width_z(const fc_wall *w, const double *z, int nz,
                           double y)
{
	double open = 0;
	for (int k = 0; k < nz; k++) {
		double zc = 0.5 * (z[k] + z[k + 1]);
		if (zc < 0.135 && fc_wall_in_hole(w, y - w->ou, zc - w->ov))
			open += z[k + 1] - z[k];
	}
	return open;
}

static void test_study_grid(void **state)
{
	(void)state;
	const double cells[] = {0.008, 0.0022, 0.0047};
	for (int c = 0; c < 3; c++) {
		fc_params prm;
		fc_params_default(&prm);
		char set[64];
		snprintf(set, sizeof set, "study.cell=%g", cells[c]);
		FC_ASSERT_OK(fc_params_set(&prm, set));
		fc_package *pkg;
		FC_ASSERT_OK(fc_package_from_params(&prm, &pkg));
		fc_grid_opts go;
		double *nodes[3];
		FC_ASSERT_OK(fc_study_grid(&prm, pkg, &go, nodes));
		const fc_wall *w = &pkg->wall[FC_WALL_XLO];
		const fc_hole *h = &w->holes[0];
		/* the slot's width, at its middle */
		FC_ASSERT_CLOSE(open_width_z(w, nodes[2], go.n[2], w->ou + h->u),
		                h->h, 1e-12, 0);
		/* the board's thickness along x */
		double board = 0;
		for (int i = 0; i < go.n[0]; i++) {
			double xc = 0.5 * (nodes[0][i] + nodes[0][i + 1]);
			if (xc > pkg->lo.x && xc < pkg->lo.x + pkg->board)
				board += nodes[0][i + 1] - nodes[0][i];
		}
		FC_ASSERT_CLOSE(board, pkg->board, 1e-12, 0);
		/* no cell in the package wider than study.cell, none much
		 * narrower than a fifth of it */
		for (int a = 0; a < 3; a++) {
			double lo = fc_v3_get(pkg->lo, a), hi = fc_v3_get(pkg->hi, a);
			for (int i = 0; i < go.n[a]; i++) {
				double x0 = nodes[a][i], x1 = nodes[a][i + 1];
				if (x0 < lo - 1e-12 || x1 > hi + 1e-12)
					continue;
				assert_true(x1 - x0 <= cells[c] * (1 + 1e-9));
				assert_true(x1 - x0 >= 0.19 * cells[c]);
			}
			assert_true(fabs(nodes[a][go.n[a]] - nodes[a][0] - go.len[a]) <
			            1e-12);
		}
		for (int a = 0; a < 3; a++)
			fc_free(nodes[a]);
		fc_package_destroy(&pkg);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_roundtrip),
		cmocka_unit_test(test_overlaps),
		cmocka_unit_test(test_malformed),
		cmocka_unit_test(test_sphere_list),
		cmocka_unit_test(test_study_grid),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
