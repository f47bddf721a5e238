"""One payload per joint, four ways (nlp, closed form, bisection, the paper's sweep), one entry
point (:func:`solve.solve`) and one result type."""
