% Which available objects can contain something?
%
% Input:  KB facts class/1, instance/1, quality/2, quality_index/2, holds/2,
%         membership/3; available/1 (rocs query --available a,b,c)
% Const:  share, per mille (default 500): a class counts as a container when at least
%         this share of its instances are hollow
% Output: can_contain(X,M): available X is hollow in M per mille of its instances
%         (an observed instance: 1000)
%
% Hollow means a hollowness quality above the lowest one: qualities are ordered by their
% centroid, and the lowest holds the objects without a cavity (the paper sanitizes their
% hollowness to 0).
#const share = 500.

hollow(Q) :- quality(Q,hollowness), quality_index(Q,N), N > 0.
hollow_share(X,M) :- available(X), class(X), M = #sum { V,Q : membership(X,Q,V), hollow(Q) }.
hollow_share(X,1000) :- available(X), instance(X), holds(X,Q), hollow(Q).
can_contain(X,M) :- hollow_share(X,M), M >= share.

#show can_contain/2.
