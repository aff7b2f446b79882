/* Reports: Markdown and self-contained HTML from one list of items. */
#include "fruitcool/post.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef enum { ITEM_TEXT, ITEM_TABLE, ITEM_FIGURE } item_kind;

typedef struct item {
	item_kind kind;
	char *text;      /* text, or figure caption */
	char *path;      /* figure */
	int ncol, nrow;  /* table */
	char **cells;    /* (nrow + 1) * ncol, header first */
} item;

struct fc_report {
	char *title;
	int n, cap;
	item *it;
};

fc_status fc_report_create(const char *title, fc_report **out)
{
	fc_report *r;
	FC_CALLOC(r, 1);
	r->title = fc_strdup(title);
	if (!r->title) {
		fc_free(r);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	*out = r;
	return FC_OK;
}

void fc_report_destroy(fc_report **rp)
{
	if (!rp || !*rp)
		return;
	fc_report *r = *rp;
	for (int i = 0; i < r->n; i++) {
		fc_free(r->it[i].text);
		fc_free(r->it[i].path);
		if (r->it[i].cells)
			for (int k = 0; k < (r->it[i].nrow + 1) * r->it[i].ncol; k++)
				fc_free(r->it[i].cells[k]);
		fc_free(r->it[i].cells);
	}
	fc_free(r->it);
	fc_free(r->title);
	fc_free(r);
	*rp = NULL;
}

static fc_status push(fc_report *r, item **out)
{
	if (r->n == r->cap) {
		int cap = r->cap ? 2 * r->cap : 16;
		item *n = fc_realloc(r->it, (size_t)cap, sizeof *n);
		FC_CHECK(n, FC_ERR_NOMEM, "out of memory");
		r->it = n;
		r->cap = cap;
	}
	*out = &r->it[r->n++];
	memset(*out, 0, sizeof **out);
	return FC_OK;
}

fc_status fc_report_text(fc_report *r, const char *fmt, ...)
{
	char buf[16384];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof buf, fmt, ap);
	va_end(ap);
	item *it = NULL;
	FC_TRY(push(r, &it));
	it->kind = ITEM_TEXT;
	it->text = fc_strdup(buf);
	FC_CHECK(it->text, FC_ERR_NOMEM, "out of memory");
	return FC_OK;
}

fc_status fc_report_table(fc_report *r, int ncol, int nrow,
                          const char *const *head, const char *const *cells)
{
	item *it = NULL;
	FC_TRY(push(r, &it));
	it->kind = ITEM_TABLE;
	it->ncol = ncol;
	it->nrow = nrow;
	it->cells = fc_calloc((size_t)(nrow + 1) * ncol, sizeof *it->cells);
	FC_CHECK(it->cells, FC_ERR_NOMEM, "out of memory");
	for (int k = 0; k < ncol; k++)
		it->cells[k] = fc_strdup(head[k]);
	for (int k = 0; k < nrow * ncol; k++)
		it->cells[ncol + k] = fc_strdup(cells[k]);
	for (int k = 0; k < (nrow + 1) * ncol; k++)
		FC_CHECK(it->cells[k], FC_ERR_NOMEM, "out of memory");
	return FC_OK;
}

fc_status fc_report_figure(fc_report *r, const char *png, const char *caption)
{
	item *it = NULL;
	FC_TRY(push(r, &it));
	it->kind = ITEM_FIGURE;
	it->path = fc_strdup(png);
	it->text = fc_strdup(caption ? caption : "");
	FC_CHECK(it->path && it->text, FC_ERR_NOMEM, "out of memory");
	return FC_OK;
}

static void html_escape(FILE *f, const char *s)
{
	for (; *s; s++) {
		if (*s == '<')
			fputs("&lt;", f);
		else if (*s == '>')
			fputs("&gt;", f);
		else if (*s == '&')
			fputs("&amp;", f);
		else
			fputc(*s, f);
	}
}

/* Inline Markdown of our own texts: `code` and **bold**. */
static void html_inline(FILE *f, const char *s)
{
	int code = 0, bold = 0;
	for (; *s; s++) {
		if (*s == '`') {
			fputs(code ? "</code>" : "<code>", f);
			code = !code;
		} else if (!code && s[0] == '*' && s[1] == '*') {
			fputs(bold ? "</b>" : "<b>", f);
			bold = !bold;
			s++;
		} else {
			char c[2] = {*s, 0};
			html_escape(f, c);
		}
	}
	if (code)
		fputs("</code>", f);
	if (bold)
		fputs("</b>", f);
}

static void html_text(FILE *f, const char *text)
{
	/* lines: "# " headings, "- " list items, blank lines end paragraphs */
	char *copy = fc_strdup(text);
	if (!copy)
		return;
	int in_list = 0, in_par = 0;
	for (char *ln = copy; ln;) {
		char *e = strchr(ln, '\n');
		if (e)
			*e = '\0';
		int h = 0;
		while (ln[h] == '#')
			h++;
		if (h && ln[h] == ' ') {
			if (in_par)
				fputs("</p>\n", f), in_par = 0;
			if (in_list)
				fputs("</ul>\n", f), in_list = 0;
			fprintf(f, "<h%d>", h);
			html_inline(f, ln + h + 1);
			fprintf(f, "</h%d>\n", h);
		} else if (ln[0] == '-' && ln[1] == ' ') {
			if (in_par)
				fputs("</p>\n", f), in_par = 0;
			if (!in_list)
				fputs("<ul>\n", f), in_list = 1;
			fputs("<li>", f);
			html_inline(f, ln + 2);
			fputs("</li>\n", f);
		} else if (!ln[0]) {
			if (in_par)
				fputs("</p>\n", f), in_par = 0;
			if (in_list)
				fputs("</ul>\n", f), in_list = 0;
		} else {
			if (in_list)
				fputs("</ul>\n", f), in_list = 0;
			if (!in_par)
				fputs("<p>", f), in_par = 1;
			else
				fputc(' ', f);
			html_inline(f, ln);
		}
		ln = e ? e + 1 : NULL;
	}
	if (in_par)
		fputs("</p>\n", f);
	if (in_list)
		fputs("</ul>\n", f);
	fc_free(copy);
}

static void base64(FILE *f, const unsigned char *d, size_t n)
{
	static const char t[] =
		"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
	for (size_t i = 0; i < n; i += 3) {
		unsigned v = (unsigned)d[i] << 16;
		if (i + 1 < n)
			v |= (unsigned)d[i + 1] << 8;
		if (i + 2 < n)
			v |= d[i + 2];
		fputc(t[(v >> 18) & 63], f);
		fputc(t[(v >> 12) & 63], f);
		fputc(i + 1 < n ? t[(v >> 6) & 63] : '=', f);
		fputc(i + 2 < n ? t[v & 63] : '=', f);
	}
}

fc_status fc_report_write(const fc_report *r, const char *dir)
{
	char path[4200];
	/* Markdown */
	FC_TRY(fc_path_join(path, sizeof path, dir, "report.md"));
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	fprintf(f.fp, "# %s\n\n", r->title);
	for (int i = 0; i < r->n; i++) {
		const item *it = &r->it[i];
		if (it->kind == ITEM_TEXT) {
			fprintf(f.fp, "%s\n\n", it->text);
		} else if (it->kind == ITEM_FIGURE) {
			fprintf(f.fp, "![%s](%s)\n\n*%s*\n\n", it->text, it->path,
			        it->text);
		} else {
			for (int row = 0; row <= it->nrow; row++) {
				for (int c = 0; c < it->ncol; c++)
					fprintf(f.fp, "| %s ", it->cells[row * it->ncol + c]);
				fprintf(f.fp, "|\n");
				if (row == 0) {
					for (int c = 0; c < it->ncol; c++)
						fprintf(f.fp, "| --- ");
					fprintf(f.fp, "|\n");
				}
			}
			fprintf(f.fp, "\n");
		}
	}
	FC_TRY(fc_file_commit(&f));
	/* HTML, figures embedded */
	FC_TRY(fc_path_join(path, sizeof path, dir, "report.html"));
	FC_TRY(fc_file_open(&f, path, 0));
	FILE *o = f.fp;
	fprintf(o, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
	           "<title>");
	html_escape(o, r->title);
	fprintf(o, "</title>\n<style>\nbody{font-family:sans-serif;max-width:60em;"
	           "margin:2em auto;line-height:1.4;color:#222}\n"
	           "table{border-collapse:collapse;margin:1em 0}\n"
	           "td,th{border:1px solid #bbb;padding:0.25em 0.6em;text-align:right}\n"
	           "th{background:#eee}\nfigure{margin:1.5em 0}\n"
	           "img{max-width:100%%}\nfigcaption{font-size:0.9em;color:#555}\n"
	           "code{background:#f4f4f4;padding:0 0.2em}\n</style>\n</head>\n"
	           "<body>\n<h1>");
	html_escape(o, r->title);
	fprintf(o, "</h1>\n");
	for (int i = 0; i < r->n; i++) {
		const item *it = &r->it[i];
		if (it->kind == ITEM_TEXT) {
			html_text(o, it->text);
		} else if (it->kind == ITEM_TABLE) {
			fprintf(o, "<table>\n");
			for (int row = 0; row <= it->nrow; row++) {
				fprintf(o, "<tr>");
				for (int c = 0; c < it->ncol; c++) {
					fprintf(o, row ? "<td>" : "<th>");
					html_inline(o, it->cells[row * it->ncol + c]);
					fprintf(o, row ? "</td>" : "</th>");
				}
				fprintf(o, "</tr>\n");
			}
			fprintf(o, "</table>\n");
		} else {
			char img[4200];
			char *data = NULL;
			size_t n = 0;
			fc_status st = fc_path_join(img, sizeof img, dir, it->path);
			if (st == FC_OK)
				st = fc_file_read_all(img, &data, &n);
			fprintf(o, "<figure>\n");
			if (st == FC_OK) {
				fprintf(o, "<img alt=\"");
				html_escape(o, it->text);
				fprintf(o, "\" src=\"data:image/png;base64,");
				base64(o, (const unsigned char *)data, n);
				fprintf(o, "\">\n");
			} else {
				fc_error_clear();
				fprintf(o, "<p>(figure %s missing)</p>\n", it->path);
			}
			fc_free(data);
			fprintf(o, "<figcaption>");
			html_inline(o, it->text);
			fprintf(o, "</figcaption>\n</figure>\n");
		}
	}
	fprintf(o, "</body>\n</html>\n");
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
}
