% a query with a syntax error on line 2
answer(X) :- holds(X, Q) Q = flatness_3.
#show answer/1.
