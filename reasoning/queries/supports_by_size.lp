% Which available objects can support a given object, judged by size?
%
% Input:  KB facts class/1, instance/1, quality/2, quality_index/2, holds/2,
%         membership/3; available/1
% Const:  target, the object to be supported, a class or an instance (default cup);
%         by, the property whose ranks are compared (default size)
% Output: supports(X,S,T): available X has a flat top and its rank S for `by` is at
%         least the target's rank T
%
% An object's rank for a property is the index of its quality: an instance's held quality,
% a class's most common one (the higher index on a tie). Size qualities are ordered by
% their centroid's mean extent; in the RoCS data size is normalised by the largest extent,
% so there the rank compares bulk of proportions, not metres.
% No rank for the target (unknown name or no quality of `by`) makes the program
% unsatisfiable, so a typo is an error rather than an empty answer.
#const target = cup.
#const by = size.

object(target).
object(X) :- available(X).

top(X,P,M) :- object(X), class(X), property(P), M = #max { V,Q : membership(X,Q,V), quality(Q,P) }, M > 0.
rank(X,P,N) :- top(X,P,M), N = #max { I,Q : membership(X,Q,M), quality(Q,P), quality_index(Q,I) }.
rank(X,P,N) :- object(X), instance(X), holds(X,Q), quality(Q,P), quality_index(Q,N).

flat(X) :- rank(X,flatness,N), N > 0.
supports(X,S,T) :- available(X), X != target, flat(X), rank(X,by,S), rank(target,by,T), S >= T.

:- not rank(target,by,_).

#show supports/3.
