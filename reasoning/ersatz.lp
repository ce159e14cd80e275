% ERSATZ-style substitution: which available object stands in for a missing tool?
%
% Input, the KB facts (schema in kb_exporters/asp.py):
%   class/1, instance/1, property/1, physical/1, functional/1, quality/2,
%   holds/2, membership/3 (per mille)
% Input, the query (reasoning/substitution.py writes these):
%   missing(T)           the missing tool, a class
%   available(X)         a candidate, a class or an observed instance
%   task(K), needs(K,P)  optional: the task and the functional properties it needs
%   prefer(P,W)          optional: the task's own weight W of property P (replaces the defaults)
%   excluded(X)          optional: X misses a hard requirement of the task (reasoning/tasks.lp)
%   requirements_decide  optional: the task has hard requirements, and meeting them all is
%                        what makes a candidate adequate (the score then only ranks)
%   weight(physical,W), weight(functional,W), weight(task,W)   integer weights
%   adequacy(A)          per mille of the missing tool's self-similarity a substitute must reach
% Output (pair_shared/5, pair_contribution/4, pair_score/3, tool_self_score/2 hold the same
% per pair (T,X) of the missing tool and a candidate: they depend on the KB alone, which is
% what lets reasoning/prepared.py ground them once for every pair):
%   score(X,S)           S = sum over P of weight(P) * sum over qualities Q of P of
%                        min(m_T(Q), m_X(Q))
%   contribution(X,P,C)  the part of score(X,_) that property P carried (weighted)
%   shared(X,Q,O,C)      quality Q is shared by X and T with overlap O per mille, carrying C
%   self_score(S)        the score of the missing tool against itself
%   eligible(X)          X is available and not excluded
%   choose(X)            the eligible candidate #maximize selects (one per optimal answer
%                        set, so tied candidates come out as several optimal answer sets)
%   adequate             the chosen candidate reaches adequacy of the self-similarity
%   substitute(X)        choose(X), when adequate
%   declined             no adequate substitute
%   none_eligible        every candidate misses a requirement (so none is chosen)

% --- the pairs to score: (missing tool, candidate). One question scores its own pairs;
%     a server that grounds the KB once (reasoning/prepared.py) adds every pair, so that
%     everything up to the selection is fixed by the KB alone and grounded as facts
tool(T) :- missing(T).
object(T) :- missing(T).
object(X) :- available(X).
pair(T,X) :- missing(T), available(X).

% --- fuzzy memberships: a class has its proportions, an observed instance 1000 for what it holds
m(X,Q,M) :- object(X), class(X), membership(X,Q,M), M > 0.
m(X,Q,1000) :- object(X), instance(X), holds(X,Q).

% --- weights: what an object is for (functional) above what it is like (physical),
%     and what the task needs above the rest
%     (an absolute extension weighs only where the task prefers it, so plain similarity
%     stays the paper's ten)
#defined prefer/2.
#defined excluded/1.
#defined requirements_decide/0.
needed(P) :- task(K), needs(K,P), functional(P).
preferred(P) :- prefer(P,_).
weight_of(P,W) :- physical(P), not preferred(P), weight(physical,W).
weight_of(P,W) :- functional(P), not needed(P), not preferred(P), weight(functional,W).
weight_of(P,W) :- needed(P), not preferred(P), weight(task,W).
weight_of(P,W) :- prefer(P,W), property(P).

% --- overlap quality by quality: min of the two memberships, weighted by its property
pair_shared(T,X,Q,M1,M1*W) :- pair(T,X), m(T,Q,M1), m(X,Q,M2), M1 <= M2, quality(Q,P), weight_of(P,W), W > 0.
pair_shared(T,X,Q,M2,M2*W) :- pair(T,X), m(T,Q,M1), m(X,Q,M2), M2 < M1, quality(Q,P), weight_of(P,W), W > 0.
pair_contribution(T,X,P,C) :- pair(T,X), property(P), C = #sum { V,Q : pair_shared(T,X,Q,_,V), quality(Q,P) }.
pair_score(T,X,S) :- pair(T,X), S = #sum { C,P : pair_contribution(T,X,P,C) }.
tool_self_score(T,S) :- tool(T), S = #sum { M*W,Q : m(T,Q,M), quality(Q,P), weight_of(P,W) }.

% --- the question's scores
shared(X,Q,O,C) :- missing(T), available(X), pair_shared(T,X,Q,O,C).
contribution(X,P,C) :- missing(T), available(X), pair_contribution(T,X,P,C).
score(X,S) :- missing(T), available(X), pair_score(T,X,S).
self_score(S) :- missing(T), tool_self_score(T,S).

% --- selection: exactly one eligible candidate, the best; a tie leaves several optimal
%     answer sets; none when every candidate misses a requirement
eligible(X) :- available(X), not excluded(X).
none_eligible :- not eligible(_).
{ choose(X) : eligible(X) } 1.
:- not choose(_), eligible(_).
#maximize { S,X : choose(X), score(X,S) }.

% --- adequacy: a robot must be able to decline; a task's requirements, when it has any,
%     decide instead of the likeness to the tool (a cup holds soup as a bowl does, however
%     unlike a bowl it is)
adequate :- choose(X), score(X,S), self_score(T), adequacy(A), 1000*S >= A*T, not requirements_decide.
adequate :- choose(_), requirements_decide.
substitute(X) :- choose(X), adequate.
declined :- choose(_), not adequate.
declined :- none_eligible.

#show score/2.
#show contribution/3.
#show shared/4.
#show self_score/1.
#show choose/1.
#show adequate/0.
#show substitute/1.
#show declined/0.
#show eligible/1.
#show none_eligible/0.
