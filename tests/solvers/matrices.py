"""Test matrices with the structure of the step's systems (diagonal first in each row, as the step assembles them)."""

import numpy as np
import scipy.sparse as sp


def viscous_like_matrix(n_side, stiffness, mass=10.0):
    """c I + G_μ on an n_side² grid graph with μ = stiffness inside a central square and 1 outside:
    the structure of the implicit viscous system (diagonal first in each row)."""
    n = n_side * n_side
    ii, jj = np.meshgrid(np.arange(n_side), np.arange(n_side), indexing="ij")
    inside = (abs(ii - n_side / 2) < n_side / 6) & (abs(jj - n_side / 2) < n_side / 6)
    mu = np.where(inside.ravel(), stiffness, 1.0)
    rows, cols, vals = [], [], []
    idx = np.arange(n).reshape(n_side, n_side)
    for a, b in ((idx[:-1, :], idx[1:, :]), (idx[:, :-1], idx[:, 1:])):
        a, b = a.ravel(), b.ravel()
        k = 2 * mu[a] * mu[b] / (mu[a] + mu[b])
        rows += [a, b]
        cols += [b, a]
        vals += [-k, -k]
    rows, cols, vals = map(np.concatenate, (rows, cols, vals))
    off = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    diag = mass - np.asarray(off.sum(axis=1)).ravel()
    # rebuild row by row with the diagonal first, as the step's assembly stores it
    indptr = [0]
    indices, data = [], []
    for i in range(n):
        lo, hi = off.indptr[i], off.indptr[i + 1]
        indices += [i] + list(off.indices[lo:hi])
        data += [diag[i]] + list(off.data[lo:hi])
        indptr.append(len(indices))
    return (sp.csr_matrix((np.array(data), np.array(indices, np.int32), np.array(indptr, np.int32)), shape=(n, n)),
            inside.ravel())


def graph_laplacian(n):
    """Neumann 5-point Laplacian on an n × n grid with random positive edge weights (singular)."""
    rng = np.random.default_rng(3)
    idx = np.arange(n * n).reshape(n, n)
    rows = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    cols = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    w = rng.uniform(0.5, 2.0, rows.size)
    W = sp.coo_matrix((w, (rows, cols)), shape=(n * n, n * n))
    W = (W + W.T).tocsr()
    return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()


def diagonal_first(M):
    M = sp.csr_matrix(M)
    M.sort_indices()
    n = M.shape[0]
    rows = np.repeat(np.arange(n), np.diff(M.indptr))
    order = np.lexsort((np.where(M.indices == rows, -1, M.indices), rows))
    return sp.csr_matrix((M.data[order], M.indices[order].astype(np.int32), M.indptr.astype(np.int32)), shape=M.shape)
