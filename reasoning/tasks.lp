% Tasks as hard requirements: which candidates a task excludes, and why.
%
% Loaded together with reasoning/ersatz.lp (which reads excluded/1 and defines m/3).
% Input, the KB facts (schema in kb_exporters/asp.py): class/1, instance/1, holds/2,
%   membership/3 (per mille)
% Input, the task (reasoning/tasks.py compiles a task of config/rocs.yaml into these):
%   task(K)                    the task
%   requirement(K,R)           R is a hard requirement of K (R names it: "capacity >= 200 ml")
%   requirement_share(R,S)     a class meets R when S per mille of its instances hold a
%                              quality that meets it
%   quality_meets(R,Q)         quality Q's centroid lies within R's bounds
% Output:
%   meets(X,R)                 candidate X meets requirement R
%   misses(X,R)                candidate X misses requirement R
%   excluded(X)                X misses at least one requirement: it is not chosen
%   requirements_decide        the task has requirements: meeting them all makes a
%                              candidate adequate (ersatz.lp)

% A class meets R when enough of its instances hold a quality that does (the memberships
% of a property's qualities add up to the class's share of instances holding them).
meets(X,R) :- available(X), class(X), task(K), requirement(K,R), requirement_share(R,S),
              #sum { M,Q : m(X,Q,M), quality_meets(R,Q) } >= S.
% An observed instance meets R when the quality it holds does.
meets(X,R) :- available(X), instance(X), task(K), requirement(K,R), holds(X,Q), quality_meets(R,Q).
misses(X,R) :- available(X), task(K), requirement(K,R), not meets(X,R).
excluded(X) :- misses(X,_).
requirements_decide :- task(K), requirement(K,_).

#show meets/2.
#show misses/2.
