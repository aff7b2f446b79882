/* The hypre Struct system shared by the pressure and the scalars. */
#include "flow/flow_impl.h"

#ifdef FC_HAVE_MPI
#include "flow/hstruct.h"
#include "grid/grid_impl.h"

void fc_hstruct_create(const fc_grid *g, int nent, HYPRE_Int offs[][3],
                       int symmetric, fc_hstruct *h)
{
	h->comm = *(MPI_Comm *)fc_grid_comm_ptr(g);
	const int ext[3] = {g->sx, g->sy, g->sz};
	for (int a = 0; a < 3; a++) {
		h->ilo[a] = g->off[a];
		h->ihi[a] = g->off[a] + g->n[a] - 1;
		h->vlo[a] = g->off[a] - FC_NG;
		h->vhi[a] = g->off[a] - FC_NG + ext[a] - 1;
	}
	HYPRE_StructGridCreate(h->comm, 3, &h->grid);
	HYPRE_StructGridSetExtents(h->grid, h->ilo, h->ihi);
	HYPRE_StructGridAssemble(h->grid);
	HYPRE_StructStencilCreate(3, nent, &h->stencil);
	for (int e = 0; e < nent; e++)
		HYPRE_StructStencilSetElement(h->stencil, e, offs[e]);
	HYPRE_StructMatrixCreate(h->comm, h->grid, h->stencil, &h->A);
	if (symmetric)
		HYPRE_StructMatrixSetSymmetric(h->A, 1);
	HYPRE_StructMatrixInitialize(h->A);
	HYPRE_StructVectorCreate(h->comm, h->grid, &h->bv);
	HYPRE_StructVectorCreate(h->comm, h->grid, &h->xv);
	HYPRE_StructVectorInitialize(h->bv);
	HYPRE_StructVectorInitialize(h->xv);
}

void fc_hstruct_destroy(fc_hstruct *h)
{
	HYPRE_StructVectorDestroy(h->bv);
	HYPRE_StructVectorDestroy(h->xv);
	HYPRE_StructMatrixDestroy(h->A);
	HYPRE_StructStencilDestroy(h->stencil);
	HYPRE_StructGridDestroy(h->grid);
}

void fc_hstruct_set_entry(fc_hstruct *h, HYPRE_Int e, double *vals)
{
	HYPRE_StructMatrixSetBoxValues2(h->A, h->ilo, h->ihi, 1, &e, h->vlo,
	                                h->vhi, vals);
}

void fc_hstruct_set_vector(fc_hstruct *h, HYPRE_StructVector v, double *x)
{
	HYPRE_StructVectorSetBoxValues2(v, h->ilo, h->ihi, h->vlo, h->vhi, x);
	HYPRE_StructVectorAssemble(v);
}

void fc_hstruct_get_vector(fc_hstruct *h, HYPRE_StructVector v, double *x)
{
	HYPRE_StructVectorGetBoxValues2(v, h->ilo, h->ihi, h->vlo, h->vhi, x);
}

void fc_hstruct_pfmg_options(HYPRE_StructSolver s, int relax)
{
	HYPRE_StructPFMGSetRelaxType(s, relax);
	HYPRE_StructPFMGSetRAPType(s, 0); /* Galerkin coarse operators */
	HYPRE_StructPFMGSetNumPreRelax(s, 1);
	HYPRE_StructPFMGSetNumPostRelax(s, 1);
	HYPRE_StructPFMGSetSkipRelax(s, 1);
}
#endif
