/* post: histograms, figures, reports. */
#include "fc_test.h"

#include <string.h>

#include "fruitcool/post.h"

static void test_histogram(void **state)
{
	(void)state;
	double v[6] = {0.1, 0.2, 0.2, 0.9, 1.5, NAN};
	double w[6] = {1, 1, 2, 1, 1, 1};
	double x[5], y[5];
	fc_histogram(v, w, 6, 0, 1, 4, x, y);
	/* bins [0,.25) [.25,.5) [.5,.75) [.75,1): weights 4, 0, 0, 1 */
	FC_ASSERT_CLOSE(x[4], 1.0, 0, 1e-15);
	FC_ASSERT_CLOSE(y[0], 0.8, 1e-15, 0);
	FC_ASSERT_CLOSE(y[3], 0.2, 1e-15, 0);
	FC_ASSERT_CLOSE(y[1] + y[2], 0, 0, 0);
}

static int png_ok(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return 0;
	unsigned char s[8] = {0};
	size_t n = fread(s, 1, 8, f);
	fclose(f);
	return n == 8 && s[1] == 'P' && s[2] == 'N' && s[3] == 'G';
}

static void test_figures_and_report(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("post");
	char base[600], path[700];
	double x[3] = {0, 1, 2}, y[3] = {1, 3, 2};
	fc_fig_series s = {3, x, y, "data", 0};
	fc_fig_opts o = {"title", "x", "y", 0, 0, 0, 0, 0, 320, 240};
	snprintf(base, sizeof base, "%s/lines", dir);
	fc_status st = fc_fig_lines(base, &o, &s, 1);
#ifdef FC_HAVE_PLPLOT
	FC_ASSERT_OK(st);
	snprintf(path, sizeof path, "%s.png", base);
	assert_true(png_ok(path));
	snprintf(path, sizeof path, "%s.svg", base);
	assert_true(fc_path_exists(path));
	double xc[3] = {0, 1, 2}, yc[2] = {0, 1}, val[6] = {1, 2, NAN, 4, 5, 6};
	snprintf(base, sizeof base, "%s/map", dir);
	FC_ASSERT_OK(fc_fig_map(base, &o, 3, 2, xc, yc, val, 0, 0, "v"));
#else
	assert_int_equal(st, FC_ERR_ARG);
#endif
	fc_report *r;
	FC_ASSERT_OK(fc_report_create("A <study>", &r));
	FC_ASSERT_OK(fc_report_text(r, "## Results\nPressure drop **141 Pa** in `box`.\n\n- one\n- two"));
	const char *head[2] = {"quantity", "value"};
	const char *cells[2] = {"dp", "141.2"};
	FC_ASSERT_OK(fc_report_table(r, 2, 1, head, cells));
	FC_ASSERT_OK(fc_report_figure(r, "lines.png", "a line"));
	FC_ASSERT_OK(fc_report_write(r, dir));
	fc_report_destroy(&r);
	assert_null(r);
	char *md, *html;
	snprintf(path, sizeof path, "%s/report.md", dir);
	FC_ASSERT_OK(fc_file_read_all(path, &md, NULL));
	assert_non_null(strstr(md, "# A <study>"));
	assert_non_null(strstr(md, "| dp | 141.2 |"));
	snprintf(path, sizeof path, "%s/report.html", dir);
	FC_ASSERT_OK(fc_file_read_all(path, &html, NULL));
	assert_non_null(strstr(html, "<title>A &lt;study&gt;</title>"));
	assert_non_null(strstr(html, "<h2>Results</h2>"));
	assert_non_null(strstr(html, "<b>141 Pa</b>"));
	assert_non_null(strstr(html, "<td>141.2</td>"));
#ifdef FC_HAVE_PLPLOT
	assert_non_null(strstr(html, "src=\"data:image/png;base64,iVBOR"));
#endif
	fc_free(md);
	fc_free(html);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_histogram),
		cmocka_unit_test(test_figures_and_report),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
